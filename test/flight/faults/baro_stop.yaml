# The barometer's topic stops for good in the mission: no height source left; land.
faults:
  - {at: 12.0, duration: 100.0, what: topic_stop, topic: baro/pressure}
