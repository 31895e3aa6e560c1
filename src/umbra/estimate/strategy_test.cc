// Strategy files: the shipped TOML, the built-in copies, parsing details and the round trip.
#include "umbra/estimate/strategy.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "umbra/testing/shared_data.h"

namespace umbra::estimate {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::IsSupersetOf;

const std::vector<std::string> kShipped = {
    "apf", "apf_csd",       "apf_vsd",    "bihs",          "ihs",
    "ps",  "bihs_adaptive", "bihs_turns", "bihs_everyday", "sir"};

fs::path ScheduleDir() { return testing::SourceDir() / "data" / "schedules"; }

std::string Read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Equal configurations, but for where they came from (source, partitions_source).
void ExpectSame(const StrategyConfig& a, const StrategyConfig& b) {
  EXPECT_EQ(a.strategy, b.strategy);
  EXPECT_EQ(a.budget, b.budget);
  const SamplerConfig &sa = a.sampler, &sb = b.sampler;
  EXPECT_EQ(sa.partitions, sb.partitions);
  EXPECT_EQ(sa.cap_deg, sb.cap_deg);
  EXPECT_EQ(sa.translation_cap_mm, sb.translation_cap_mm);
  EXPECT_EQ(sa.sigma_scale, sb.sigma_scale);
  EXPECT_EQ(sa.estimate, sb.estimate);
  EXPECT_EQ(sa.merge_weights, sb.merge_weights);
  EXPECT_EQ(sa.schedules, sb.schedules);
  EXPECT_EQ(sa.stages, sb.stages);
  EXPECT_EQ(a.prediction, b.prediction);
  EXPECT_EQ(a.mixture, b.mixture);
  EXPECT_EQ(a.polish, b.polish);
  EXPECT_EQ(a.restart, b.restart);
  EXPECT_EQ(a.retry, b.retry);
}

TEST(Strategy, BuiltinFilesAreTheShippedFiles) {
  EXPECT_THAT(BuiltinStrategyNames(), IsSupersetOf(kShipped));
  for (const char* f : {"partitions.toml", "partitions_shoulders_with_arms.toml", "bihs.toml",
                        "sir.toml", "ps.toml"}) {
    const fs::path p = ScheduleDir() / f;
    UMBRA_REQUIRE_FILE(p);
    EXPECT_EQ(BuiltinScheduleFile(f), Read(p)) << f;
  }
  for (const std::string& name : kShipped) {
    const fs::path p = ScheduleDir() / (name + ".toml");
    UMBRA_REQUIRE_FILE(p);
    SCOPED_TRACE(name);
    ExpectSame(LoadStrategy(p), BuiltinStrategy(name));
    EXPECT_EQ(BuiltinStrategy(name).strategy, name);
  }
  EXPECT_TRUE(BuiltinScheduleFile("nothing.toml").empty());
  // Partition files are no strategies.
  for (const std::string& name : BuiltinStrategyNames()) EXPECT_NE(name.rfind("partitions", 0), 0u);
  const StrategyConfig bihs = BuiltinStrategy("bihs");
  EXPECT_EQ(bihs.sampler.partitions_source, "builtin:partitions_shoulders_with_arms.toml");
  for (const PartitionDef& d : bihs.sampler.partitions) {
    if (d.name == "upper_arm_left") {
      EXPECT_THAT(d.parameters, ElementsAre("SBL.rt", "SBL.rn", "SBL.rb", "OAL.rn", "OAL.rb"));
    }
  }
}

TEST(Strategy, RoundTripThroughToml) {
  for (const std::string& name : kShipped) {
    SCOPED_TRACE(name);
    const StrategyConfig c = BuiltinStrategy(name);
    const std::string text = ToToml(c);
    const StrategyConfig back = ParseStrategy(text, "dump of " + name, {});
    ExpectSame(c, back);
    auto body = [](const std::string& t) { return t.substr(t.find('\n')); };  // drop the header
    EXPECT_EQ(body(ToToml(back)), body(text));
  }
}

TEST(Strategy, MotionTablesAndTheAdditionsRoundTrip) {
  StrategyConfig c = BuiltinStrategy("apf");
  const std::string text = ToToml(c);
  const std::string tables =
      "[motion]\nsigma_scale = { lower_torso = 2, \"BEC.rt\" = 3 }\n"
      "[prediction]\nvelocity_damping = 0.25\n"
      "[mixture]\nfraction = 0.2\nsigma_scale = { \"BEC.rn\" = 6 }\n";
  const std::string with =
      text.substr(0, text.find("[motion]")) + tables + text.substr(text.find("[weights]"));
  const StrategyConfig back = ParseStrategy(with, "motion.toml", {});
  EXPECT_EQ(back.sampler.sigma_scale,
            (std::map<std::string, double>{{"lower_torso", 2.0}, {"BEC.rt", 3.0}}));
  EXPECT_EQ(back.sampler.cap_deg, 12.5);  // the default, [motion] gave only sigma_scale
  EXPECT_EQ(back.prediction.velocity_damping, (std::map<std::string, double>{{"*", 0.25}}));
  EXPECT_EQ(back.mixture.fraction, 0.2);
  EXPECT_EQ(back.mixture.sigma_scale, (std::map<std::string, double>{{"BEC.rn", 6.0}}));
  ExpectSame(back, ParseStrategy(ToToml(back), "again", {}));
  // A schedule's own factors, a polish, restarts and a retry round-trip too.
  StrategyConfig wide = back;
  wide.retry = {1.25, 7, {{"lower_torso", 2.0}, {"BEC.rn", 6.0}}};
  wide.polish = {300, 0.5, false, {PolishConfig::Start::kPrevious}, 3, 1.5};
  wide.restart = {10, 2, 30, 0.5, {{"upper_arm_left", "lower_arm_left"}, {"LS.qb + US.qb"}}};
  wide.sampler.schedules.begin()->second.sigma_scale = {{"lower_torso", 4.0}, {"BEC.rb", 2.5}};
  ExpectSame(wide, ParseStrategy(ToToml(wide), "wide", {}));
  const StrategyConfig table =
      ParseStrategy(text.substr(0, text.find("[motion]")) +
                        "[prediction]\nvelocity_damping = { \"*\" = 0.1, lower_torso = 0.9 }\n" +
                        text.substr(text.find("[weights]")),
                    "table.toml", {});
  EXPECT_EQ(table.prediction.velocity_damping,
            (std::map<std::string, double>{{"*", 0.1}, {"lower_torso", 0.9}}));
}

TEST(Strategy, BihsPolishesFromThreeStartsAndRestartsEveryLimb) {
  using Start = PolishConfig::Start;
  const StrategyConfig c = BuiltinStrategy("bihs");
  EXPECT_EQ(c.polish.evaluations, 2000);
  EXPECT_THAT(c.polish.starts, ElementsAre(Start::kMean, Start::kBest, Start::kPrevious));
  EXPECT_EQ(c.restart.samples, 200);
  ASSERT_EQ(c.restart.groups.size(), 4u);
  EXPECT_THAT(c.restart.groups[0], ElementsAre("upper_arm_left", "lower_arm_left"));
  // The thesis's strategies have none of the additions.
  for (const char* bare : {"sir", "apf", "apf_vsd", "apf_csd", "ps", "ihs", "bihs_adaptive"}) {
    SCOPED_TRACE(bare);
    const StrategyConfig t = BuiltinStrategy(bare);
    EXPECT_EQ(t.prediction, PredictionConfig{});
    EXPECT_EQ(t.mixture, MixtureConfig{});
    EXPECT_EQ(t.polish, PolishConfig{});
    EXPECT_EQ(t.restart, RestartConfig{});
    EXPECT_EQ(t.retry, RetryConfig{});
  }
  // A step of single parameters and partitions, written without spaces, reads back normalised.
  const std::string text = ToToml(c);
  const std::string with = text.substr(0, text.find("groups = ")) +
                           "groups = [[\"LS.qb+head\"]]\n" +
                           text.substr(text.find("\n", text.find("groups = ")) + 1);
  const StrategyConfig back = ParseStrategy(with, "spine.toml", {});
  EXPECT_THAT(back.restart.groups, ElementsAre(ElementsAre("LS.qb + head")));
  ExpectSame(back, ParseStrategy(ToToml(back), "again", {}));
}

TEST(Strategy, BihsHasTheThreeStepsOfFig414) {
  const SamplerConfig c = BuiltinStrategy("bihs").sampler;
  ASSERT_EQ(c.stages.size(), 3u);
  ASSERT_EQ(c.stages[0].sequences.size(), 1u);
  EXPECT_THAT(c.stages[0].sequences[0][0].partitions, ElementsAre("*"));
  EXPECT_EQ(c.schedules.at(c.stages[0].schedule).layers, 10);  // "BIHS with 10 layers"
  for (int s : {1, 2}) {
    ASSERT_EQ(c.stages[s].sequences.size(), 5u);
    // Five distinct sequences: orders and partition sizes differ.
    std::set<std::string> shapes;
    for (const auto& seq : c.stages[s].sequences) {
      std::string shape;
      for (const StepDef& step : seq) {
        for (const std::string& p : step.partitions) shape += p + "+";
        shape += "|";
      }
      shapes.insert(shape);
    }
    EXPECT_EQ(shapes.size(), 5u);
  }
  // Step 2 holds the four leg partitions, step 3 the head and the four arm partitions.
  std::set<std::string> legs, arms;
  for (const StepDef& step : c.stages[1].sequences[0])
    legs.insert(step.partitions.begin(), step.partitions.end());
  for (const StepDef& step : c.stages[2].sequences[0])
    arms.insert(step.partitions.begin(), step.partitions.end());
  EXPECT_EQ(legs, (std::set<std::string>{"upper_leg_left", "lower_leg_left", "upper_leg_right",
                                         "lower_leg_right"}));
  EXPECT_EQ(arms, (std::set<std::string>{"head", "upper_arm_left", "lower_arm_left",
                                         "upper_arm_right", "lower_arm_right"}));
}

TEST(Strategy, ParsesShorthandsAndDefaults) {
  const StrategyConfig c = ParseStrategy(R"(
strategy = "custom"
estimate = "best"
budget = 5000
[motion]
cap_deg = 10
[weights]
function = "ab"
a = 16
b = 8
[schedule.a]
layers = 3
alpha = 0.5
beta = 8
[schedule.b]
layers = 2
survival = [0.5, 0.25]
diffusion = "variance"
[schedule.c]
layers = 4
weight = "ab"
a = 16
b = 8
[schedule.d]
adaptive = true
survival = 0.3
[[stage]]
particles = 100
schedule = "a"
sequences = [["lower_torso + upper_torso", { partitions = ["head"], schedule = "b", particles = 7 }]]
)",
                                         "inline", {});
  EXPECT_EQ(c.strategy, "custom");
  EXPECT_EQ(c.budget, 5000);
  const SamplerConfig& sc = c.sampler;
  EXPECT_EQ(sc.estimate, SamplerConfig::Estimate::kBest);
  EXPECT_EQ(sc.cap_deg, 10.0);
  EXPECT_EQ(sc.merge_weights, WeightFunction::AB(16, 8));
  EXPECT_EQ(sc.partitions_source, "builtin:partitions.toml");
  EXPECT_EQ(sc.partitions.size(), 11u);
  const Schedule& a = sc.schedules.at("a");
  EXPECT_THAT(a.alpha, ElementsAre(0.5, 0.5, 0.5));
  EXPECT_THAT(a.beta, ElementsAre(8, 8, 8));
  EXPECT_EQ(a.diffusion, Diffusion::kPlain);
  const Schedule& b = sc.schedules.at("b");
  EXPECT_THAT(b.alpha, ElementsAre(1.0, 0.5));  // default: first layer with the motion model
  EXPECT_THAT(b.survival, ElementsAre(0.5, 0.25));
  EXPECT_TRUE(b.beta.empty());
  EXPECT_EQ(b.diffusion, Diffusion::kVariance);
  EXPECT_EQ(sc.schedules.at("c").weight, WeightFunction::Kind::kAB);
  const Schedule& d = sc.schedules.at("d");
  EXPECT_TRUE(d.adaptive);
  EXPECT_EQ(d.r, 0.1);
  EXPECT_EQ(d.min_particles, 20);
  EXPECT_EQ(d.particles_per_dof, 20.0);
  ASSERT_EQ(sc.stages.size(), 1u);
  const auto& seq = sc.stages[0].sequences[0];
  ASSERT_EQ(seq.size(), 2u);
  EXPECT_THAT(seq[0].partitions, ElementsAre("lower_torso", "upper_torso"));
  EXPECT_EQ(seq[0].schedule, "");
  EXPECT_THAT(seq[1].partitions, ElementsAre("head"));
  EXPECT_EQ(seq[1].schedule, "b");
  EXPECT_EQ(seq[1].particles, 7);
}

TEST(Strategy, ReadsPartitionsRelativeToTheFile) {
  const fs::path dir = testing::ScratchDir("estimate_strategy_rel");
  std::ofstream(dir / "my_partitions.toml") << R"(
[[partition]]
name = "everything_but_legs"
parameters = ["BEC.x", "BEC.y"]
parts = ["BEC"]
)";
  std::ofstream(dir / "s.toml") << R"(
partitions = "my_partitions.toml"
[schedule.s]
layers = 1
[[stage]]
particles = 10
schedule = "s"
sequences = [["everything_but_legs"]]
)";
  const SamplerConfig c = LoadStrategy(dir / "s.toml").sampler;
  ASSERT_EQ(c.partitions.size(), 1u);
  EXPECT_EQ(c.partitions[0].name, "everything_but_legs");
  EXPECT_THAT(c.partitions[0].parts, ElementsAre("BEC"));
  EXPECT_EQ(c.partitions_source, (dir / "my_partitions.toml").string());
}

TEST(Strategy, ACopyOfAShippedStrategyStillFindsItsShippedPartitions) {
  // bihs.toml names partitions_shoulders_with_arms.toml, which is not beside the copy.
  const fs::path dir = testing::ScratchDir("estimate_strategy_copy");
  std::ofstream(dir / "my_bihs.toml") << BuiltinScheduleFile("bihs.toml");
  const StrategyConfig copy = LoadStrategy(dir / "my_bihs.toml");
  const StrategyConfig shipped = BuiltinStrategy("bihs");
  EXPECT_EQ(copy.sampler.partitions_source, "builtin:partitions_shoulders_with_arms.toml");
  EXPECT_EQ(copy.sampler.partitions, shipped.sampler.partitions);
  // A file of that name beside the strategy wins over the shipped one.
  std::ofstream(dir / "partitions_shoulders_with_arms.toml")
      << BuiltinScheduleFile("partitions_shoulders_with_arms.toml");
  EXPECT_EQ(LoadStrategy(dir / "my_bihs.toml").sampler.partitions_source,
            (dir / "partitions_shoulders_with_arms.toml").string());
  // "builtin:NAME" asks for the shipped one whatever lies beside the strategy.
  std::ofstream(dir / "forced.toml") << R"(
partitions = "builtin:partitions_shoulders_with_arms.toml"
[schedule.s]
layers = 1
[[stage]]
particles = 10
schedule = "s"
sequences = [["head"]]
)";
  EXPECT_EQ(LoadStrategy(dir / "forced.toml").sampler.partitions_source,
            "builtin:partitions_shoulders_with_arms.toml");
}

TEST(Strategy, SplitSumTrimsNamesAndKeepsEmptyOnes) {
  EXPECT_THAT(SplitSum("a + b+c"), ElementsAre("a", "b", "c"));
  EXPECT_THAT(SplitSum(" LS.qb\t"), ElementsAre("LS.qb"));
  EXPECT_THAT(SplitSum("a + "), ElementsAre("a", ""));
  EXPECT_THAT(SplitSum(""), ElementsAre(""));
}

TEST(Strategy, ABaseStrategyIsMergedTableByTable) {
  // bihs_turns is BIHS with the pelvis's rotational spreads widened and no retries: [motion]
  // and [retry] merge key by key (cap_deg, translation_cap_mm and the retry's frames and
  // spreads stay the base's), everything else is the base's.
  StrategyConfig turns = BuiltinStrategy("bihs_turns");
  const StrategyConfig bihs = BuiltinStrategy("bihs");
  EXPECT_EQ(turns.strategy, "bihs_turns");
  EXPECT_EQ(turns.sampler.sigma_scale,
            (std::map<std::string, double>{{"BEC.rt", 6.0}, {"BEC.rn", 6.0}, {"BEC.rb", 3.0}}));
  EXPECT_EQ(turns.sampler.partitions_source, bihs.sampler.partitions_source);
  EXPECT_EQ(bihs.retry.error_ratio, 1.0);
  EXPECT_EQ(bihs.retry.frames, 40);
  // bihs_everyday is BIHS with three times the restart samples, everything else the base's.
  StrategyConfig everyday = BuiltinStrategy("bihs_everyday");
  EXPECT_EQ(everyday.restart.samples, 3 * bihs.restart.samples);
  everyday.strategy = bihs.strategy;
  everyday.restart.samples = bihs.restart.samples;
  ExpectSame(everyday, bihs);
  EXPECT_EQ(turns.retry.error_ratio, 0.0);
  EXPECT_EQ(turns.retry.sigma_scale, bihs.retry.sigma_scale);
  turns.strategy = bihs.strategy;
  turns.sampler.sigma_scale = bihs.sampler.sigma_scale;
  turns.retry.error_ratio = bihs.retry.error_ratio;
  ExpectSame(turns, bihs);

  // A user's file on a built-in base: the base's partitions stay built in; a file base's
  // partitions resolve next to that file; a [[stage]] list replaces the base's.
  const fs::path dir = testing::ScratchDir("estimate_strategy_base");
  std::ofstream(dir / "mine.toml") << "base = \"bihs\"\n[polish]\nevaluations = 10\n";
  const StrategyConfig mine = LoadStrategy(dir / "mine.toml");
  EXPECT_EQ(mine.sampler.partitions_source, "builtin:partitions_shoulders_with_arms.toml");
  EXPECT_EQ(mine.polish.evaluations, 10);
  EXPECT_EQ(mine.polish.starts, bihs.polish.starts);
  EXPECT_EQ(mine.sampler.stages, bihs.sampler.stages);
  fs::create_directories(dir / "sub");
  std::ofstream(dir / "sub" / "parts.toml")
      << "[[partition]]\nname = \"all\"\nparameters = [\"BEC.x\"]\n";
  std::ofstream(dir / "sub" / "base.toml")
      << "partitions = \"parts.toml\"\n[schedule.s]\nlayers = 1\n"
         "[[stage]]\nparticles = 10\nschedule = \"s\"\nsequences = [[\"all\"]]\n";
  std::ofstream(dir / "derived.toml")
      << "base = \"sub/base.toml\"\n[schedule.t]\nlayers = 2\nbeta = [4, 8]\n"
         "[[stage]]\nparticles = 20\nschedule = \"t\"\nsequences = [[\"all\"]]\n";
  const SamplerConfig derived = LoadStrategy(dir / "derived.toml").sampler;
  EXPECT_EQ(derived.partitions_source, (dir / "sub" / "parts.toml").string());
  EXPECT_EQ(derived.schedules.size(), 2u);  // s from the base, t from the file
  ASSERT_EQ(derived.stages.size(), 1u);
  EXPECT_EQ(derived.stages[0].particles, 20);
  EXPECT_EQ(derived.stages[0].schedule, "t");
}

}  // namespace
}  // namespace umbra::estimate
