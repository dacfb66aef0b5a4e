// Scene parsing, defaults and validation: every error names its JSON path and value.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/material.hpp"
#include "engine/scene.hpp"
#include "engine/types.hpp"

using namespace pipeflow;

namespace {
std::vector<InputIssue> issues_of(const std::string& text) {
  try {
    scene_from_json(parse_json_text(text, "test.json"));
  } catch (const InputError& e) {
    return e.issues();
  }
  return {};
}
bool has_issue(const std::vector<InputIssue>& v, const std::string& path, const std::string& fragment = "") {
  for (const auto& i : v)
    if (i.path == path && i.text().find(fragment) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST(Scene, DefaultsAreThePapersTableI) {
  const Scene s = scene_from_json(Json::object());
  EXPECT_EQ(s.contact_model, ContactModel::Brilliantov);
  EXPECT_DOUBLE_EQ(s.material.young_modulus, 1e8);
  EXPECT_DOUBLE_EQ(s.material.poisson_ratio, 0.24);
  EXPECT_DOUBLE_EQ(s.material.friction, 0.5);
  EXPECT_DOUBLE_EQ(s.material.restitution, 0.5);
  ASSERT_EQ(s.species.size(), 1u);
  EXPECT_DOUBLE_EQ(s.species[0].diameter, 0.0024);
  EXPECT_DOUBLE_EQ(s.species[0].density, 2650);
  EXPECT_DOUBLE_EQ(s.pipe.length, 1.0);
  EXPECT_DOUBLE_EQ(s.time.dt, 5e-7);
  EXPECT_DOUBLE_EQ(s.initial.radial_speed, 0.014);
}

TEST(Scene, GrainCountFollowsTheVolumeFraction) {
  // N = round(phi pi R^2 L / (pi d^3 / 6)): D/d = 5, phi = 0.2 gives 0.2 * 15625 = 3125 exactly.
  const Scene s = scene_from_json(Json::object());
  EXPECT_EQ(s.grain_counts()[0], 3125);
  Scene t = scene_from_json(parse_json_text(R"({"volume_fraction":0.4,"pipe":{"aspect_ratio":8}})", "t"));
  EXPECT_EQ(t.grain_counts()[0], 16000);  // 0.4 * 64 * 1 m / (2/3 * 2.4 mm) = 16000
}

TEST(Scene, RayleighTimeMatchesReference) {
  // Contact reference notes §1d (docs/validation.md): T_R = 3.3374e-5 s for the Table I material; dt = 0.0150 T_R.
  const Scene s = scene_from_json(Json::object());
  EXPECT_NEAR(s.rayleigh_time(), 3.3374e-5, 0.0001e-5);
}

TEST(Scene, RoundTripsThroughJson) {
  const Scene s = scene_from_json(parse_json_text(
      R"({"pipe":{"texture":{"kind":"helix","pitch":0.1,"starts":2}},"species":[{"diameter":0.002,"volume_share":0.3},{"diameter":0.003,"volume_share":0.7}]})",
      "t"));
  const Scene t = scene_from_json(scene_to_json(s));
  EXPECT_EQ(scene_to_json(s), scene_to_json(t));
  EXPECT_EQ(t.pipe.texture.starts, 2);
  EXPECT_DOUBLE_EQ(t.texture_diameter(), 0.003);  // default grain_diameter = d_ref
}

TEST(Scene, UnknownKeysAreErrorsWithTheirPath) {
  auto v = issues_of(R"({"material":{"youngs_modulus":1e8},"pipe":{"lenght":1}, "foo":1})");
  EXPECT_TRUE(has_issue(v, "material.youngs_modulus", "unknown key"));
  EXPECT_TRUE(has_issue(v, "pipe.lenght", "unknown key"));
  EXPECT_TRUE(has_issue(v, "foo", "unknown key"));
  EXPECT_EQ(v.size(), 3u);
}

TEST(Scene, WrongTypesNameTheKey) {
  auto v = issues_of(R"({"volume_fraction":"0.2","pipe":{"texture":{"kind":"helix","starts":1.5}}})");
  EXPECT_TRUE(has_issue(v, "volume_fraction", "must be a number"));
  EXPECT_TRUE(has_issue(v, "pipe.texture.starts", "must be an integer"));
}

TEST(Scene, MalformedJsonReportsLineAndColumn) {
  try {
    parse_json_text("{\n  \"volume_fraction\": 0.2,\n  \"pipe\": {\"length\": }\n}", "bad.json");
    FAIL();
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("bad.json"), std::string::npos) << w;
    EXPECT_NE(w.find("line 3"), std::string::npos) << w;
    EXPECT_NE(w.find("column 22"), std::string::npos) << w;
  }
}

TEST(Scene, NonPhysicalValuesAreRejected) {
  EXPECT_TRUE(has_issue(issues_of(R"({"species":[{"diameter":0}]})"), "species[0].diameter", "> 0"));
  EXPECT_TRUE(has_issue(issues_of(R"({"species":[{"diameter":-1e-3}]})"), "species[0].diameter"));
  EXPECT_TRUE(has_issue(issues_of(R"({"volume_fraction":0.64})"), "volume_fraction", "0.64"));
  EXPECT_TRUE(has_issue(issues_of(R"({"pipe":{"aspect_ratio":0.9}})"), "pipe.aspect_ratio", "at least 1"));
  EXPECT_TRUE(has_issue(issues_of(R"({"material":{"restitution":0}})"), "material.restitution"));
  EXPECT_TRUE(has_issue(issues_of(R"({"material":{"restitution":1.01}})"), "material.restitution"));
  EXPECT_TRUE(has_issue(issues_of(R"({"material":{"poisson_ratio":0.5}})"), "material.poisson_ratio"));
  EXPECT_TRUE(has_issue(issues_of(R"({"material":{"poisson_ratio":-1}})"), "material.poisson_ratio"));
  EXPECT_TRUE(has_issue(issues_of(R"({"material":{"friction":-0.1}})"), "material.friction"));
  EXPECT_TRUE(has_issue(issues_of(R"({"material":{"young_modulus":0}})"), "material.young_modulus"));
  EXPECT_TRUE(has_issue(issues_of(R"({"species":[{"volume_share":0.5},{"diameter":0.001,"volume_share":0.4}]})"),
                        "species", "sum to 1"));
  EXPECT_TRUE(has_issue(issues_of(R"({"species":[{"diameter":0.002},{"diameter":0.001}]})"),
                        "species[0].volume_share", "required"));
  EXPECT_TRUE(has_issue(issues_of(R"({"time":{"duration":1,"transient":1}})"), "time.transient"));
}

TEST(Scene, TimeStepBeyondStabilityNamesTheLimit) {
  // 0.3 T_R = 1.0012e-5 s for Table I: 2e-5 s must be rejected, 1e-5 s accepted.
  auto v = issues_of(R"({"time":{"dt":2e-5}})");
  ASSERT_TRUE(has_issue(v, "time.dt", "Rayleigh time"));
  EXPECT_NE(v[0].text().find("3.33738e-05"), std::string::npos) << v[0].text();
  EXPECT_TRUE(issues_of(R"({"time":{"dt":1e-5}})").empty());
}

TEST(Scene, AutoTimeStepFollowsTheRule) {
  // Table I at D/d = 5: v_s = sqrt(g D) = 0.343 m/s, elastic pp contact time 1.2506e-4 s (the
  // closed form, itself checked against an integrated impact in material_test), / 14 = 8.93e-6 s,
  // above the cap 0.25 T_R = 8.343e-6 s; 1 ms / 8.343e-6 s = 119.9 -> 120 steps per sample.
  const Scene s = scene_from_json(Json::parse(R"({"time":{"dt":"auto"}})"));
  EXPECT_TRUE(s.time.dt_auto);
  EXPECT_DOUBLE_EQ(s.time.dt, 1e-3 / 120);
  EXPECT_EQ(s.sample_every_steps(), 120);
  // Stiffer grains (Y = 1e10): T_R shrinks 10x, the cap 8.343e-7 s governs again; a large pipe
  // (D/d = 40, Y = 1e8) lowers v_s, lengthening t_c, so the cap still holds: dt never exceeds it.
  const Scene stiff = scene_from_json(Json::parse(R"({"material":{"young_modulus":1e10},"time":{"dt":"auto"}})"));
  EXPECT_LE(stiff.time.dt, 0.25 * stiff.rayleigh_time());
  EXPECT_GT(stiff.time.dt, 0.24 * stiff.rayleigh_time());
  // Where the contact-time rule governs: D/d = 20 gives v_s = sqrt(g D) = 0.686 m/s and
  // t_c / 14 = 7.78e-6 s, below the cap 8.343e-6 s.
  const Scene wide = scene_from_json(Json::parse(R"({"pipe":{"aspect_ratio":20},"time":{"dt":"auto"}})"));
  const double r = 1.2e-3, m = 2650 * 4.0 / 3.0 * kPi * r * r * r;
  const double t_c = hertz_contact_time(hertz_k(wide.material, 0.5 * r), 0.5 * m, std::sqrt(kGravity * 0.048));
  EXPECT_LT(t_c / 14, 0.25 * wide.rayleigh_time());
  EXPECT_LE(wide.time.dt, t_c / 14);
  EXPECT_GT(wide.time.dt, 0.99 * t_c / 14);  // shortened only to fit whole steps per sample
  // liggghts-hertz takes 28 steps per contact: 1.2506e-4 s / 28 = 4.466e-6 s -> 224 per sample.
  const Scene lig = scene_from_json(Json::parse(R"({"contact_model":"liggghts-hertz","time":{"dt":"auto"}})"));
  EXPECT_EQ(lig.sample_every_steps(), 224);
  EXPECT_DOUBLE_EQ(lig.time.dt, 1e-3 / 224);
}

TEST(Scene, AutoTimeStepResolvesTheGivenImpactSpeed) {
  // time.impact_speed replaces sqrt(g D) in the rule: at 3 m/s the Table I pair's elastic contact
  // time is t_c(3) = t_c(v_s) (3 / v_s)^(-1/5) (x_max ~ v^(4/5), t_c ~ x_max / v), here the closed
  // form itself; / 14 steps, then shortened to whole steps per 1 ms sample.
  const Scene s = scene_from_json(Json::parse(R"({"time":{"dt":"auto","impact_speed":3}})"));
  const double r = 1.2e-3, m = 2650 * 4.0 / 3.0 * kPi * r * r * r;
  const double t_c = hertz_contact_time(hertz_k(s.material, 0.5 * r), 0.5 * m, 3.0);
  EXPECT_LE(s.time.dt, t_c / 14);
  EXPECT_GT(s.time.dt, 0.99 * t_c / 14);
  EXPECT_LT(s.time.dt, 0.8 * scene_from_json(Json::parse(R"({"time":{"dt":"auto"}})")).time.dt);
  // The key is consumed: the stored scene holds only the resolved dt.
  EXPECT_FALSE(scene_to_json(s)["time"].contains("impact_speed"));
  EXPECT_TRUE(has_issue(issues_of(R"({"time":{"dt":1e-6,"impact_speed":3}})"), "time.impact_speed",
                        "only with \"dt\": \"auto\""));
  EXPECT_TRUE(has_issue(issues_of(R"({"time":{"dt":"auto","impact_speed":-1}})"), "time.impact_speed",
                        "(0, 1000] m/s"));
  EXPECT_TRUE(has_issue(issues_of(R"({"time":{"dt":"auto","impact_speed":"fast"}})"), "time.impact_speed",
                        "(0, 1000] m/s"));
}

TEST(Scene, AdaptiveTimeStepStartsFromTheAutoRuleAndIsStoredAsAsked) {
  // "adaptive": the first interval's step is the auto rule's; the stored scene says "adaptive"
  // (each interval's step is resolved while the run goes) and keeps impact_speed, the floor of
  // the design speed, so that the stored scene parses back to the same run.
  const Scene a = scene_from_json(Json::parse(R"({"time":{"dt":"adaptive","impact_speed":3}})"));
  const Scene b = scene_from_json(Json::parse(R"({"time":{"dt":"auto","impact_speed":3}})"));
  EXPECT_TRUE(a.time.dt_adaptive);
  EXPECT_TRUE(a.time.dt_auto);
  EXPECT_FALSE(b.time.dt_adaptive);
  EXPECT_EQ(a.time.dt, b.time.dt);
  const Json stored = scene_to_json(a);
  EXPECT_EQ(stored["time"]["dt"], "adaptive");
  EXPECT_EQ(stored["time"]["impact_speed"], 3.0);
  const Scene again = scene_from_json(stored);
  EXPECT_TRUE(again.time.dt_adaptive);
  EXPECT_EQ(again.time.dt, a.time.dt);
  EXPECT_EQ(again.velocity_scale(), 3.0);
  // The rule at a speed: monotone (t_c ~ v^-1/5), a whole number of steps per interval.
  const double fast = a.auto_time_step_at(30.0, 1e-3), slow = a.auto_time_step_at(3.0, 1e-3);
  EXPECT_LT(fast, slow);
  EXPECT_DOUBLE_EQ(1e-3 / fast, std::round(1e-3 / fast));
  EXPECT_DOUBLE_EQ(a.sample_spacing(), 1e-3);
}

TEST(Scene, AutoTimeStepIsTheOnlyTextAccepted) {
  EXPECT_TRUE(has_issue(issues_of(R"({"time":{"dt":"fast"}})"), "time.dt", "\"auto\""));
  EXPECT_TRUE(has_issue(issues_of(R"({"time":{"dt":"fast"}})"), "time.dt", "\"adaptive\""));
}

TEST(Scene, TextureMustBePeriodicInThePipe) {
  auto v = issues_of(R"({"pipe":{"length":1.0,"texture":{"kind":"helix","pitch":0.03}}})");
  ASSERT_TRUE(has_issue(v, "pipe.texture.pitch", "not a whole number"));
  // The message names both the pipe length and the pitch.
  EXPECT_NE(v[0].message.find("1 / 0.03"), std::string::npos) << v[0].message;
  EXPECT_TRUE(issues_of(R"({"pipe":{"length":1.0,"texture":{"kind":"rings","pitch":0.02}}})").empty());
}

TEST(Scene, TextureGrainsTooLargeForThePipe) {
  auto v = issues_of(R"({"pipe":{"aspect_ratio":2,"texture":{"kind":"helix","pitch":0.05,"grain_diameter":0.0024}}})");
  EXPECT_TRUE(has_issue(v, "pipe.texture.grain_diameter", "too large"));
}

TEST(Scene, KeysOfOtherTextureKindsAreUnknown) {
  // "pitch" means nothing for a plain pipe: a typo-like misplacement is reported, not ignored.
  EXPECT_TRUE(has_issue(issues_of(R"({"pipe":{"texture":{"kind":"none","pitch":0.05}}})"),
                        "pipe.texture.pitch", "unknown key"));
  EXPECT_TRUE(has_issue(issues_of(R"({"pipe":{"texture":{"kind":"random"}}})"), "pipe.texture.count"));
  EXPECT_TRUE(has_issue(issues_of(R"({"pipe":{"texture":{"kind":"spiral"}}})"), "pipe.texture.kind"));
}

TEST(Scene, PrefixIsPrependedToEveryPath) {
  try {
    scene_from_json(parse_json_text(R"({"volume_fraction":2})", "t"), "base");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.issues()[0].path, "base.volume_fraction");
  }
}

TEST(Scene, AssignmentsSetDottedKeys) {
  Json doc = Json::object();
  apply_assignment(doc, "material.restitution=1");
  apply_assignment(doc, "contact_model=liggghts-hertz");
  EXPECT_EQ(doc["material"]["restitution"], 1);
  EXPECT_EQ(doc["contact_model"], "liggghts-hertz");
  EXPECT_THROW(apply_assignment(doc, "novalue"), InputError);
}
