// Tuning / measuring tool (not a test): flies the wall follower in the closed-loop harness.
//   planner_loop <hall|corridor|lroom|path/to/world.yaml> [left|right] [t_max] [key=value ...]
// keys: bearing_deg gain slow stop turn lost gap rate fit rep literal wn lead
#include <cstdio>
#include <cstdlib>
#include <string>

#include "loop_harness.h"

using namespace uav_indoor_nav::planner;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: planner_loop <hall|corridor|lroom|world.yaml> [left|right] [t_max] [key=value...]\n");
    return 2;
  }
  const std::string w = argv[1];
  harness::Grid g = w == "hall" ? harness::hall() : w == "corridor" ? harness::corridorLoop()
                  : w == "corridor2.5" ? harness::corridorLoop(2.5) : w == "corridor2" ? harness::corridorLoop(2.0)
                  : w == "lroom" ? harness::lRoom() : harness::loadMapServer(w);
  WallFollowParams p;
  if (argc > 2 && std::string(argv[2]) == "right") p.side = Side::kRight;
  const double t_max = argc > 3 ? std::atof(argv[3]) : 200.0;
  bool full = false;  // fly t_max even after the loop closed
  for (int i = 4; i < argc; ++i) {
    std::string kv = argv[i];
    const auto e = kv.find('=');
    const std::string k = kv.substr(0, e);
    const double v = std::atof(kv.c_str() + e + 1);
    if (k == "bearing_deg") p.field.target_bearing = v * M_PI / 180.0;
    else if (k == "gain") p.gain = v;
    else if (k == "slow") p.slow_distance = v;
    else if (k == "stop") p.stop_distance = v;
    else if (k == "turn") p.turn_distance = v;
    else if (k == "hyst") p.turn_hysteresis = v;
    else if (k == "lost") p.lost_distance = v;
    else if (k == "gap") p.gap_length = v;
    else if (k == "rate") p.heading_rate = v;
    else if (k == "fit") p.fit_range = v;
    else if (k == "rep") p.field.repulsive_gain = v;
    else if (k == "literal") p.literal = v != 0.0;
    else if (k == "wn") p.velocity_bandwidth = v;
    else if (k == "lead") p.max_lead = v;
    else if (k == "vmax") p.max_speed = v;
    else if (k == "full") full = v != 0.0;
    else if (k == "guard") p.guard_distance = v;
    else if (k == "guard_stop") p.guard_stop = v;
    else if (k == "minwall") p.min_wall_length = v;
    else if (k == "wmin") p.window_min = v * M_PI / 180.0;
    else if (k == "wmax") p.window_max = v * M_PI / 180.0;
    else if (k == "gaps") p.gap_closing = v != 0.0;
    else if (k == "clear") p.clearance_check = v != 0.0;
    else if (k == "centre") p.passage_centring = v != 0.0;
    else if (k == "orbit") p.orbit_escape = v != 0.0;
    else if (k == "stuck") p.stuck_recovery = v != 0.0;
    else if (k == "junction") p.junction_turns = v != 0.0;
    else if (k == "stall") p.stall_escape = v != 0.0;
    else if (k == "cg") p.centring_gain = v;
    else if (k == "blind") p.blind_memory_s = v;
    else if (k == "sx") g.sx = v;
    else if (k == "sy") g.sy = v;
    else if (k == "syaw") g.syaw = v;
    else { std::fprintf(stderr, "unknown key %s\n", k.c_str()); return 2; }
  }
  std::vector<Eigen::Vector2d> path;
  const harness::Result r = harness::fly(g, p, t_max, !full, &path);
  std::printf("world=%s side=%s loop_closed=%d collisions=%d min_clearance_m=%.3f distance_m=%.1f time_s=%.1f "
              "max_speed=%.2f max_ref_jump=%.4f finite=%d yaw_reversals=%d planner_orbits=%d planner_stuck=%d reason='%s'\n",
              w.c_str(), p.side == Side::kLeft ? "left" : "right", r.loop_closed, r.collisions, r.min_clearance,
              r.distance, r.time, r.max_speed, r.max_ref_jump, r.finite, r.yaw_reversals, r.island_orbits,
              r.stuck_events, r.reason.c_str());
  if (std::getenv("REVERSALS"))
    for (std::size_t i = 0; i < r.reversal_at.size(); ++i)
      std::printf("reversal at (%.2f, %.2f) t=%.2f heading mode %d\n", r.reversal_at[i].x(), r.reversal_at[i].y(),
                  r.reversal_at[i].z(), r.reversal_heading[i]);
  if (std::getenv("PATH_OUT")) {
    FILE* f = std::fopen(std::getenv("PATH_OUT"), "w");
    for (const auto& q : path) std::fprintf(f, "%.3f %.3f\n", q.x(), q.y());
    std::fclose(f);
  }
  return 0;
}
