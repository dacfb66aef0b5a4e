// Campaign specs: grid enumeration (product, zip, exclude), content-addressed run ids, and one
// test per validation error kind.
#include <gtest/gtest.h>

#include <set>

#include "sweep/spec.hpp"

using namespace pipeflow;

namespace {
Campaign parse(const std::string& text) { return campaign_from_json(Json::parse(text)); }
std::vector<InputIssue> issues_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.issues();
  }
  return {};
}
bool has(const std::vector<InputIssue>& v, const std::string& path, const std::string& fragment) {
  for (const auto& i : v)
    if (i.path == path && i.text().find(fragment) != std::string::npos) return true;
  return false;
}
const char* kBase = R"("base": {"pipe": {"length": 0.1}})";
}  // namespace

TEST(Spec, ProductOfAxes) {
  const Campaign c = parse(std::string(R"({"name":"t",)") + kBase +
                           R"(,"grid":{"volume_fraction":[0.1,0.2,0.3],"pipe.aspect_ratio":[4,5]}})");
  ASSERT_EQ(c.runs.size(), 6u);
  std::set<std::pair<double, double>> points;
  for (const auto& r : c.runs) points.insert({r.scene.volume_fraction, r.scene.pipe.aspect_ratio});
  EXPECT_EQ(points.size(), 6u);
  EXPECT_DOUBLE_EQ(c.runs[0].scene.pipe.length, 0.1);  // the base applies to every run
}

TEST(Spec, ZipVariesTogether) {
  const Campaign c = parse(std::string(R"({"name":"t",)") + kBase +
                           R"(,"grid":{"volume_fraction":[0.1,0.2]},
                             "zip":{"pipe.aspect_ratio":[4,5,6],"initial.seed":[7,8,9]}})");
  ASSERT_EQ(c.runs.size(), 6u);
  for (const auto& r : c.runs)
    EXPECT_EQ(r.scene.initial.seed, static_cast<std::uint64_t>(r.scene.pipe.aspect_ratio) + 3);
}

TEST(Spec, ExcludeRemovesMatchingPoints) {
  const Campaign c = parse(std::string(R"({"name":"t",)") + kBase +
                           R"(,"grid":{"volume_fraction":[0.1,0.2],"pipe.aspect_ratio":[4,5]},
                             "exclude":[{"volume_fraction":0.2,"pipe.aspect_ratio":4.0}]})");
  EXPECT_EQ(c.runs.size(), 3u);
  EXPECT_EQ(c.excluded, 1u);
  for (const auto& r : c.runs) EXPECT_FALSE(r.scene.volume_fraction == 0.2 && r.scene.pipe.aspect_ratio == 4);
}

TEST(Spec, RunIdIgnoresKeyOrderAndNumberSpelling) {
  const Campaign a = parse(R"({"name":"a","base":{"pipe":{"length":0.1,"aspect_ratio":5}},"grid":{"volume_fraction":[0.1]}})");
  const Campaign b = parse(R"({"grid":{"volume_fraction":[1e-1]},"base":{"pipe":{"aspect_ratio":5.0,"length":0.10}},"name":"b"})");
  ASSERT_EQ(a.runs.size(), 1u);
  EXPECT_EQ(a.runs[0].run_id, b.runs[0].run_id);
  // Spelling out a default does not change the physics, so not the id either.
  const Campaign d = parse(R"({"name":"d","base":{"pipe":{"length":0.1},"material":{"friction":0.5}},"grid":{"volume_fraction":[0.10]}})");
  EXPECT_EQ(a.runs[0].run_id, d.runs[0].run_id);
}

TEST(Spec, RunIdChangesWithAnyValue) {
  const Campaign a = parse(R"({"name":"a","base":{"pipe":{"length":0.1}},"grid":{"volume_fraction":[0.1]}})");
  const Campaign b = parse(R"({"name":"a","base":{"pipe":{"length":0.1}},"grid":{"volume_fraction":[0.1000001]}})");
  const Campaign c = parse(R"({"name":"a","base":{"pipe":{"length":0.1},"initial":{"seed":2}},"grid":{"volume_fraction":[0.1]}})");
  EXPECT_NE(a.runs[0].run_id, b.runs[0].run_id);
  EXPECT_NE(a.runs[0].run_id, c.runs[0].run_id);
  EXPECT_EQ(a.runs[0].run_id.size(), 20u);
}

TEST(Spec, CanonicalTextCarriesASchemaVersion) {
  const Scene s = scene_from_json(Json::object());
  EXPECT_NE(canonical_text(s).find(kRunIdSchema), std::string::npos);
}

TEST(SpecErrors, UnknownPath) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"pipe.lenght":[1]}})"), "grid.pipe.lenght[0]", "unknown key"));
}
TEST(SpecErrors, WrongType) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":["a"]}})"), "grid.volume_fraction[0]", "must be a number"));
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":0.2}})"), "grid.volume_fraction", "must be a list"));
}
TEST(SpecErrors, EmptyAxis) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":[]}})"), "grid.volume_fraction", "empty axis"));
}
TEST(SpecErrors, DuplicateAxis) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":[0.1]},"zip":{"volume_fraction":[0.2]}})"),
                  "zip.volume_fraction", "duplicate axis"));
}
TEST(SpecErrors, ZipLengthsDiffer) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","zip":{"volume_fraction":[0.1,0.2],"initial.seed":[1]}})"),
                  "zip.volume_fraction", "equal lengths"));
}
TEST(SpecErrors, ImpossiblePhysicsNamesTheAxisEntry) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":[0.2,0.7]}})"), "grid.volume_fraction[1]",
                  "volume_fraction = 0.7"));
}
TEST(SpecErrors, CombinationProblemsAreReportedOnce) {
  // A 1 cm helix needs L/lambda whole; with L = 0.105 m every aspect ratio fails the same way:
  // one error, not one per run.
  auto v = issues_of(R"({"name":"t","base":{"pipe":{"length":0.105}},
                        "grid":{"pipe.texture":[{"kind":"helix","pitch":0.01}],"pipe.aspect_ratio":[4,5,6]}})");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].text().find("not a whole number"), std::string::npos);
}
TEST(SpecErrors, BadBase) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","base":{"volume_fraction":2}})"), "base.volume_fraction", "0.64"));
}
TEST(SpecErrors, UnknownTopLevelKeyAndName) {
  auto v = issues_of(R"({"grid":{},"grdi":{}})");
  EXPECT_TRUE(has(v, "grdi", "unknown key"));
  EXPECT_TRUE(has(v, "name", "non-empty name"));
  EXPECT_TRUE(has(issues_of(R"({"name":"a/b"})"), "name", "letters"));
}
TEST(SpecErrors, ExcludeOfAnUnknownAxis) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":[0.1]},"exclude":[{"initial.seed":1}]})"),
                  "exclude[0].initial.seed", "not an axis"));
}
TEST(SpecErrors, EverythingExcluded) {
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"volume_fraction":[0.1]},"exclude":[{"volume_fraction":0.1}]})"),
                  "exclude", "no runs"));
}
TEST(SpecErrors, GridTooLarge) {
  std::string big = "[";
  for (int i = 0; i < 400; ++i) {
    if (i) big += ',';
    big += std::to_string(i + 1);
  }
  big += "]";
  EXPECT_TRUE(has(issues_of(R"({"name":"t","grid":{"initial.seed":)" + big + R"(,"initial.radial_speed":)" + big + "}}"),
                  "grid", "too large"));
}

TEST(Spec, ZipRowsAreJudgedAsCombinations) {
  // duration 0.4 alone clashes with the base transient 0.5, but every zip row is valid.
  const Campaign c = parse(R"({"name":"t","base":{"pipe":{"length":0.1},"time":{"duration":2.0,"transient":0.5}},
                              "zip":{"time.duration":[0.4,2.0],"time.transient":[0.1,0.5]}})");
  EXPECT_EQ(c.runs.size(), 2u);
}

TEST(SpecErrors, ProblemOfSomeCombinationsIsReportedOnceWithAPoint) {
  // A 1.5 mm texture grain is fine in a wide pipe but too large for D/d = 1.2 (R = 1.44 mm).
  auto v = issues_of(R"({"name":"t","base":{"pipe":{"length":0.1,"texture":{"kind":"rings","pitch":0.01,"grain_diameter":0.0015}}},
                        "grid":{"pipe.aspect_ratio":[1.2,5],"volume_fraction":[0.05,0.1]}})");
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].path.find("grid.pipe.aspect_ratio[0]"), std::string::npos) << v[0].path;
  EXPECT_NE(v[0].text().find("too large"), std::string::npos);
}
