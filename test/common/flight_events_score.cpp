// flight_events_score --defs config/metrics.yaml --start X Y < samples
// Reads "x y clearance" per line (the truth's samples) and prints
// "contacts N loop_closed 0|1" by common/flight_events.h: the C++ form of the contact and loop
// rules that test_metrics_definitions.py compares with metrics_node.py's on the same series.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "uav_indoor_nav/common/flight_events.h"

int main(int argc, char** argv) {
  std::string defs;
  double sx = 0.0, sy = 0.0;
  bool have_start = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--defs") && i + 1 < argc) {
      defs = argv[++i];
    } else if (!std::strcmp(argv[i], "--start") && i + 2 < argc) {
      sx = std::atof(argv[++i]);
      sy = std::atof(argv[++i]);
      have_start = true;
    } else {
      std::fprintf(stderr, "flight_events_score: unknown argument %s\n", argv[i]);
      return 2;
    }
  }
  if (defs.empty() || !have_start) {
    std::fprintf(stderr, "usage: flight_events_score --defs metrics.yaml --start X Y < 'x y clearance' lines\n");
    return 2;
  }
  try {
    uav_indoor_nav::FlightEvents ev(uav_indoor_nav::loadFlightEventDefs(defs), sx, sy);
    double x, y, c;
    long n = 0;
    while (std::scanf("%lf %lf %lf", &x, &y, &c) == 3) {
      ev.add(x, y, c);
      ++n;
    }
    std::printf("samples %ld contacts %d loop_closed %d\n", n, ev.contacts(), ev.loopClosed() ? 1 : 0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flight_events_score: %s\n", e.what());
    return 1;
  }
  return 0;
}
