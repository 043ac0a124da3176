// Steady-turn subcommands (docs/TURNS.md): `turn` (one steady turn: steer, torque, radii,
// eigenvalues) and `turn-map` (the stable turns in (speed, lean)). Their --json is the pipeline's
// serialised result (core/pipeline.h), the bytes the HTTP API answers.
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include "cli/command.h"
#include "core/input.h"
#include "core/pipeline.h"

namespace bikestab::cli {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

struct TurnOptions {
  DesignFlags design;
  std::optional<double> speed, lean, radius;
  bool hands_free = false;
  OutputFlags out;
};

void print_eigen(const char* title, const turns::TurnEigen& e) {
  std::cout << "  " << title << ": " << (e.stable ? "stable" : "unstable") << "\n";
  for (const auto& v : e.values) {
    std::string name = v.mode;
    name.resize(10, ' ');
    std::cout << "    " << name << fmt("%14.8f", v.s.real()) << "  " << fmt("%14.8f", v.s.imag()) << "\n";
  }
}

int turn_command(const TurnOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  const turns::TurnFields fields{"--speed", "--lean", "--radius", "--hands-free"};
  const auto q = turns::check_turn_query({o.speed, o.lean, o.radius, o.hands_free}, fields, errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(turn_json(*design, *q, ws, fields));
    return 0;
  }
  const turns::Turn t = analyse_turn(*design, *q, ws, fields);
  std::cout << terminal_text(design->bicycle.name) << ": steady turn (multibody model, benchmark convention)\n";
  std::cout << "  speed          " << fmt("%.10g", t.speed) << " m/s (rear contact)\n";
  std::cout << "  lean           " << fmt("%.10g", t.lean) << " rad (" << fmt("%.6g", t.lean / kDeg) << " deg)\n";
  std::cout << "  steer          " << fmt("%.10g", t.steer) << " rad\n";
  std::cout << "  steer torque   " << fmt("%.10g", t.steer_torque) << " N m\n";
  std::cout << "  radius         " << fmt("%.10g", t.radius) << " m (rear contact; front " << fmt("%.8g", t.front_radius)
            << " m)\n";
  std::cout << "  yaw rate       " << fmt("%.10g", t.yaw_rate) << " rad/s, rear wheel " << fmt("%.10g", t.spin)
            << " rad/s\n";
  std::cout << "  lateral accel  " << fmt("%.6g", t.lateral_acceleration) << " g\n";
  print_eigen("free rolling", t.free_rolling);
  print_eigen("rear-wheel rate held", t.held_rate);
  return 0;
}

struct MapOptions {
  DesignFlags design;
  std::optional<double> speed_min, speed_max, lean_max;
  OutputFlags out;
};

int turn_map_command(const MapOptions& o) {
  FieldErrors errors;
  auto design = read_design_flags(o.design, errors);
  const turns::MapFields fields{"--speed-min", "--speed-max", "--lean-max"};
  const auto r = turns::check_map_query({o.speed_min, o.speed_max, o.lean_max}, fields, errors);
  errors.throw_if_any();
  Workspace ws;
  if (o.out.json) {
    print_json(turn_map_json(*design, *r, ws));
    return 0;
  }
  const turns::TurnMap m = analyse_turn_map(*design, *r, ws);
  if (o.out.csv) {
    std::cout << "curve,speed,lean_deg\n";
    for (const auto& [name, pts] : {std::pair{"hopf", &m.hopf}, std::pair{"fold", &m.fold}, std::pair{"hands_free", &m.hands_free}})
      for (const auto& p : *pts) std::cout << name << "," << format_number(p.speed) << "," << format_number(p.lean / kDeg) << "\n";
    return 0;
  }
  std::cout << terminal_text(design->bicycle.name) << ": stable steady turns (free rolling), " << m.evaluations
            << " turn evaluations\n";
  auto opt = [](const std::optional<double>& x) { return x ? fmt("%.6f", *x) + " m/s" : std::string("none"); };
  std::cout << "  upright band       " << opt(m.weave_speed) << " to " << opt(m.capsize_speed) << "\n";
  std::cout << "  Hopf (weave) curve " << m.hopf.size() << " points, fold curve " << m.fold.size()
            << " points, hands-free curve " << m.hands_free.size() << " points\n";
  if (m.bogdanov_takens) {
    const auto& b = *m.bogdanov_takens;
    std::cout << "  Bogdanov-Takens    lean " << fmt("%.6f", b.lean / kDeg) << " deg at " << fmt("%.6f", b.speed)
              << " m/s, steer torque " << fmt("%.6f", b.steer_torque) << " N m, radius " << fmt("%.5f", b.radius) << " m\n";
  }
  if (m.largest_stable_lean)
    std::cout << "  largest stable lean " << fmt("%.6f", m.largest_stable_lean->value / kDeg) << " deg at "
              << fmt("%.5f", m.largest_stable_lean->speed) << " m/s\n";
  if (m.largest_lateral_acceleration)
    std::cout << "  largest lateral acceleration " << fmt("%.6f", m.largest_lateral_acceleration->value) << " g at "
              << fmt("%.5f", m.largest_lateral_acceleration->speed) << " m/s\n";
  return 0;
}

void add_turn_commands(CLI::App& app) {
  {
    auto o = std::make_shared<TurnOptions>();
    CLI::App* cmd = add_command(app, "turn", "a steady turn: steer, steer torque, radius and eigenvalues",
                                [o] { return turn_command(*o); });
    add_design_flags(*cmd, o->design);
    cmd->add_option("--speed", o->speed, "rear contact speed [m/s] (hands-free: a guess of the branch)")->type_name("V");
    cmd->add_option("--lean", o->lean, "lean [deg], positive to the right")->type_name("DEG");
    cmd->add_option("--radius", o->radius, "rear contact path radius [m], positive turning right")->type_name("R");
    cmd->add_flag("--hands-free", o->hands_free, "the turn at zero steer torque at this lean (speed solved for)");
    add_output_flags(*cmd, o->out, false);
  }
  {
    auto o = std::make_shared<MapOptions>();
    CLI::App* cmd = add_command(app, "turn-map", "the stable steady turns in (speed, lean): boundaries, BT point",
                                [o] { return turn_map_command(*o); });
    add_design_flags(*cmd, o->design);
    cmd->add_option("--speed-min", o->speed_min, "lowest speed [m/s] (0.5)")->type_name("V");
    cmd->add_option("--speed-max", o->speed_max, "highest speed [m/s] (10)")->type_name("V");
    cmd->add_option("--lean-max", o->lean_max, "largest lean [deg] (20)")->type_name("DEG");
    add_output_flags(*cmd, o->out, true);
  }
}

BIKESTAB_COMMANDS(add_turn_commands);

}  // namespace
}  // namespace bikestab::cli
