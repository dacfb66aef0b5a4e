// `pipeflow collide` (one two-body impact) and `pipeflow calibrate` (A_n from e).
#include <cmath>
#include <cstdio>
#include <iostream>

#include "engine/impact.hpp"
#include "engine/material.hpp"
#include "engine/types.hpp"
#include "cli/commands.hpp"

namespace pipeflow {

namespace {
Json number_or_null(double x) { return std::isfinite(x) ? Json(x) : Json(nullptr); }
}  // namespace

void add_collide_command(CLI::App& app) {
  struct Opts {
    std::string model, target = "sphere", scene;
    double speed = 0.15, angle = 0, spin = 0, dt = -1;
    std::vector<std::string> set;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("collide", "Simulate one impact of the scene's first species");
  cmd->add_option("--model", o->model, "Contact model (brilliantov | liggghts-hertz); default: the scene's");
  cmd->add_option("--speed", o->speed, "Relative approach speed V [m/s]")->check(CLI::PositiveNumber);
  cmd->add_option("--angle", o->angle, "Incidence angle from the contact normal [deg], 0 = head-on")
      ->check(CLI::Range(0.0, 89.999));
  cmd->add_option("--spin", o->spin, "Initial spin W [rad/s]; contact-point velocity v_c = v_t + r W");
  cmd->add_option("--target", o->target, "sphere (an identical sphere) or wall (flat, same material)")
      ->check(CLI::IsMember({"sphere", "wall"}));
  cmd->add_option("--dt", o->dt, "Time step [s]; default: the scene's time.dt")->check(CLI::PositiveNumber);
  cmd->add_option("--scene", o->scene, "Scene file to take the material and species from");
  cmd->add_option("--set", o->set, "Override a scene key, e.g. --set material.restitution=1");
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->callback([o]() {
    std::vector<std::string> set = o->set;
    if (!o->model.empty()) set.insert(set.begin(), "contact_model=\"" + o->model + "\"");
    const Scene scene = load_scene(o->scene, set);
    ImpactSetup s;
    s.model = scene.contact_model;
    s.material = scene.material;
    s.diameter = scene.species[0].diameter;
    s.density = scene.species[0].density;
    if (scene.contact_model == ContactModel::Brilliantov) s.a_n = scene_dissipation(scene);
    s.speed = o->speed;
    s.angle_deg = o->angle;
    s.spin = o->spin;
    s.target = o->target == "wall" ? ImpactTarget::Wall : ImpactTarget::Sphere;
    s.dt = o->dt > 0 ? o->dt : scene.time.dt;
    const ImpactResult r = simulate_impact(s);
    Json j{{"model", to_string(s.model)},
           {"target", o->target},
           {"speed", s.speed},
           {"angle_deg", s.angle_deg},
           {"spin", s.spin},
           {"dt", s.dt},
           {"normal_restitution", r.normal_restitution},
           {"tangential_restitution", number_or_null(r.tangential_restitution)},
           {"rebound_angle_deg", r.rebound_angle_deg},
           {"angular_velocity_after", r.angular_velocity_after},
           {"tangential_velocity_after", r.tangential_velocity_after},
           {"contact_point_velocity_after", r.contact_point_velocity_after},
           {"contact_duration", r.contact_duration},
           {"max_overlap", r.max_overlap},
           {"max_normal_force", r.max_normal_force},
           {"dissipation_a_n", r.a_n}};
    if (o->json) {
      std::cout << j.dump(2) << std::endl;
      return;
    }
    std::printf("%s impact on a %s at %g m/s, %g deg, spin %g rad/s, dt %g s\n", to_string(s.model).c_str(),
                o->target.c_str(), s.speed, s.angle_deg, s.spin, s.dt);
    std::printf("  normal restitution      %.6f\n", r.normal_restitution);
    std::printf("  tangential restitution  %.6f\n", r.tangential_restitution);
    std::printf("  rebound angle           %.4f deg\n", r.rebound_angle_deg);
    std::printf("  angular velocity after  %.6g rad/s\n", r.angular_velocity_after);
    std::printf("  contact duration        %.6g s (%ld steps)\n", r.contact_duration, r.steps_in_contact);
    std::printf("  max overlap             %.6g m\n", r.max_overlap);
    std::printf("  max normal force        %.6g N\n", r.max_normal_force);
  });
}

void add_calibrate_command(CLI::App& app) {
  struct Opts {
    double restitution = -1, speed = -1;
    std::string scene;
    std::vector<std::string> set;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "calibrate", "Derive the Brilliantov dissipation A_n from a restitution coefficient");
  cmd->add_option("--restitution", o->restitution, "Restitution e at the reference speed (default: material.restitution)")
      ->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--speed", o->speed, "Reference impact speed [m/s] (default: material.restitution_speed)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--scene", o->scene, "Scene file to take the material and species from");
  cmd->add_option("--set", o->set, "Override a scene key");
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->callback([o]() {
    std::vector<std::string> set = o->set;
    if (o->restitution > 0) set.push_back("material.restitution=" + std::to_string(o->restitution));
    if (o->speed > 0) set.push_back("material.restitution_speed=" + std::to_string(o->speed));
    const Scene scene = load_scene(o->scene, set);
    const double e = scene.material.restitution, v = scene.material.restitution_speed;
    const double b = brilliantov_b_for_restitution(e);
    const double a_n = scene_dissipation(scene);
    const double d = scene.d_ref();
    double rho = scene.species[0].density;
    for (const auto& sp : scene.species)
      if (sp.diameter == d) rho = sp.density;
    const double r_eff = d / 4, m_eff = 0.5 * rho * pipeflow::kPi * d * d * d / 6;
    const double k = hertz_k(scene.material, r_eff);
    Json j{{"restitution", e},        {"restitution_speed", v}, {"b", b},
           {"dissipation_a_n", a_n},  {"k", k},                 {"r_eff", r_eff},
           {"m_eff", m_eff},          {"diameter", d},          {"density", rho}};
    if (o->json) {
      std::cout << j.dump(2) << std::endl;
      return;
    }
    std::printf("Brilliantov dissipation for e = %g at %g m/s (pair of %g m spheres, rho %g kg/m^3):\n", e, v, d, rho);
    std::printf("  b = A_n (k/m_eff)^(2/5) v^(1/5) = %.10f\n", b);
    std::printf("  A_n = %.6e s   (k = %.6e N/m^1.5, m_eff = %.6e kg)\n", a_n, k, m_eff);
  });
}

}  // namespace pipeflow
