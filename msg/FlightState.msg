# The flight manager's state (latched on flight/state, published on every change and at 1 Hz).
uint8 DISARMED=0
uint8 ARMED=1
uint8 TAKING_OFF=2
uint8 HOVERING=3
uint8 MISSION=4
uint8 LANDING=5
uint8 LANDED=6
Header header
uint8 state
string state_name       # disarmed | armed | taking_off | hovering | mission | landing | landed
string reason           # why the state was entered (request, failsafe: <check>: <message>, ...)
float64 time_in_state   # [s]
bool armed              # motors may turn (every state but disarmed)
string failsafe         # action in force: none | hover | land | land_no_height | land_open_loop
bool manual_override    # a fresh manual/input is flying the vehicle
string stick_source     # idle | controller | manual | open_loop
