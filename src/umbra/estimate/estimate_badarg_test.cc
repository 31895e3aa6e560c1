// Bad strategy and partition files: each case must throw umbra::InputError naming the file and
// the key.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "umbra/estimate/estimator.h"
#include "umbra/estimate/strategy.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::estimate {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

struct Caught {
  std::string source, where, message;
};

Caught InputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return {e.source(), e.where(), e.what()};
  }
  ADD_FAILURE() << "no InputError thrown";
  return {};
}

// A minimal valid strategy with `schedule` and `stage` replacing the defaults.
std::string Strategy(const std::string& schedule, const std::string& stage,
                     const std::string& top = "") {
  return top + "\n[schedule.s]\n" + schedule + "\n[[stage]]\n" + stage + "\n";
}
const std::string kGoodSchedule = "layers = 2\nbeta = [4, 8]";
const std::string kGoodStage = "particles = 10\nschedule = \"s\"\nsequences = [[\"*\"]]";

Caught ParseError(const std::string& text) {
  return InputErrorOf([&] { ParseStrategy(text, "bad.toml", {}); });
}

TEST(EstimateBadArg, TheMinimalStrategyIsValid) {
  EXPECT_NO_THROW(ParseStrategy(Strategy(kGoodSchedule, kGoodStage), "good.toml", {}));
}

TEST(EstimateBadArg, UnknownParameterName) {
  const fs::path dir = testing::ScratchDir("estimate_badarg_param");
  std::ofstream(dir / "parts.toml") << "[[partition]]\nname = \"a\"\nparameters = [\"BEC.x\"]\n"
                                       "[[partition]]\nname = \"b\"\n"
                                       "parameters = [\"OSL.rn\", \"OSL.rx\"]\n";
  std::ofstream(dir / "s.toml") << Strategy(kGoodSchedule, kGoodStage,
                                            "partitions = \"parts.toml\"");
  const Caught c = InputErrorOf([&] { LoadStrategy(dir / "s.toml"); });
  EXPECT_THAT(c.source, HasSubstr("parts.toml"));
  EXPECT_THAT(c.where, HasSubstr("key partition[1].parameters[1]"));
  EXPECT_THAT(c.message, HasSubstr("OSL.rx"));
  // The same through PartitionTable directly.
  const Caught d = InputErrorOf([&] {
    PartitionTable({{"p", {"US.qx"}, {}}}, body::ParameterSet::Tracking(), "table.toml");
  });
  EXPECT_EQ(d.source, "table.toml");
  EXPECT_THAT(d.where, HasSubstr("partition[0].parameters[0]"));
}

TEST(EstimateBadArg, MissingLayers) {
  const Caught c = ParseError(Strategy("beta = 8", kGoodStage));
  EXPECT_EQ(c.source, "bad.toml");
  EXPECT_THAT(c.where, HasSubstr("key schedule.s.layers"));
  EXPECT_THAT(c.message, HasSubstr("missing"));
}

TEST(EstimateBadArg, NegativeParticleCount) {
  const Caught c = ParseError(
      Strategy(kGoodSchedule, "particles = -5\nschedule = \"s\"\nsequences = [[\"*\"]]"));
  EXPECT_EQ(c.source, "bad.toml");
  EXPECT_THAT(c.where, HasSubstr("key stage[0].particles"));
  EXPECT_THAT(c.where, HasSubstr("line"));
  const Caught step = ParseError(Strategy(
      kGoodSchedule,
      "particles = 5\nschedule = \"s\"\nsequences = [[{ partitions = \"*\", particles = 0 }]]"));
  EXPECT_THAT(step.where, HasSubstr("key stage[0].sequences[0][0].particles"));
  const Caught budget = ParseError("budget = -1\n" + Strategy(kGoodSchedule, kGoodStage));
  EXPECT_THAT(budget.where, HasSubstr("key budget"));
  // An allocation-sized budget is refused, not clamped.
  const Caught huge = ParseError("budget = 2000000000\n" + Strategy(kGoodSchedule, kGoodStage));
  EXPECT_THAT(huge.where, HasSubstr("key budget"));
  EXPECT_THAT(huge.message, HasSubstr("expected 0 to 1000000"));
}

TEST(EstimateBadArg, BetaScheduleLengthMismatch) {
  const Caught c = ParseError(Strategy("layers = 3\nbeta = [1, 2]", kGoodStage));
  EXPECT_EQ(c.source, "bad.toml");
  EXPECT_THAT(c.where, HasSubstr("key schedule.s.beta"));
  EXPECT_THAT(c.message, HasSubstr("2 entries but layers = 3"));
  const Caught a = ParseError(Strategy("layers = 3\nalpha = [1, 0.5, 0.5, 0.5]", kGoodStage));
  EXPECT_THAT(a.where, HasSubstr("key schedule.s.alpha"));
  const Caught s = ParseError(Strategy("layers = 3\nsurvival = [0.5]", kGoodStage));
  EXPECT_THAT(s.where, HasSubstr("key schedule.s.survival"));
}

TEST(EstimateBadArg, BadScheduleValues) {
  struct Case {
    std::string schedule, key;
  };
  for (const Case& k : std::vector<Case>{
           {"layers = 0", "schedule.s.layers"},
           {"layers = 2.5", "schedule.s.layers"},
           {"layers = 2\nbeta = [1, -1]", "schedule.s.beta[1]"},
           {"layers = 2\nalpha = 0", "schedule.s.alpha"},
           {"layers = 2\nsurvival = 1.5", "schedule.s.survival"},
           {"layers = 2\nbeta = 8\nsurvival = 0.3", "schedule.s.survival"},
           {"layers = 2\ndiffusion = \"cholesky\"", "schedule.s.diffusion"},
           {"layers = 2\nweight = \"ab\"\nbeta = 8", "schedule.s.beta"},
           {"layers = 2\nweight = \"exp\"", "schedule.s.weight"},
           {"adaptive = true\nlayers = 3", "schedule.s.layers"},
           {"adaptive = true\nalpha = 0.5", "schedule.s.alpha"},
           {"adaptive = true\nr = 1.5", "schedule.s.r"},
           {"layers = 2\nr = 0.2", "schedule.s.r"},
           {"layer = 2", "schedule.s.layer"},
           {"layers = 2\nsigma_scale = 6", "schedule.s.sigma_scale"},
           {"layers = 2\nsigma_scale = { \"BEC.rt\" = 0 }", "schedule.s.sigma_scale.BEC.rt"},
           {"layers = 2\nsigma_scale = { pelvis = 6 }", "schedule.s.sigma_scale.pelvis"},
       }) {
    SCOPED_TRACE(k.schedule);
    const Caught c = ParseError(Strategy(k.schedule, kGoodStage));
    EXPECT_EQ(c.source, "bad.toml");
    EXPECT_THAT(c.where, HasSubstr("key " + k.key));
  }
}

// A bad value in a [section] of an otherwise good strategy: the error names the file, the key,
// the line (the section's header is line 1, its first key line 2) and what was expected.
struct SectionCase {
  std::string text, key, what;
  int line = 2;
};
void ExpectSectionErrors(const std::string& section, const std::vector<SectionCase>& cases) {
  for (const SectionCase& k : cases) {
    SCOPED_TRACE(k.text);
    const Caught c =
        ParseError(Strategy(kGoodSchedule, kGoodStage, "[" + section + "]\n" + k.text));
    EXPECT_EQ(c.source, "bad.toml");
    EXPECT_THAT(c.where, HasSubstr("key " + k.key + ", line " + std::to_string(k.line)));
    EXPECT_THAT(c.message, HasSubstr(k.what));
  }
}

TEST(EstimateBadArg, BadMotionValues) {
  ExpectSectionErrors(
      "motion", {
                    {"cap_deg = 0", "motion.cap_deg", "positive"},
                    {"translation_cap_mm = \"far\"", "motion.translation_cap_mm", "number"},
                    {"sigma_scale = 2", "motion.sigma_scale", "table"},
                    {"sigma_scale = { \"BEC.rt\" = 0 }", "motion.sigma_scale.BEC.rt", "positive"},
                    {"sigma_scale = { \"*\" = 2 }", "motion.sigma_scale.*", "unknown"},
                    {"sigma_scale = { \"BEC.rq\" = 2 }", "motion.sigma_scale.BEC.rq", "BEC.rq"},
                    {"damping = 0.5", "motion.damping", "unknown key"},
                });
}

TEST(EstimateBadArg, TheOlderFormatIsRefusedWithTheNewNames) {
  ExpectSectionErrors(
      "motion",
      {
          {"velocity_damping = 0.5", "motion.velocity_damping", "[prediction] velocity_damping"},
          {"cap_deg = 10\nwide_fraction = 0.2", "motion.wide_fraction", "[mixture] fraction", 3},
          {"wide_sigma_scale = { \"BEC.rt\" = 6 }", "motion.wide_sigma_scale",
           "[mixture] sigma_scale"},
      });
  ExpectSectionErrors("refine", {{"evaluations = 10", "refine", "now [polish]", 1}});
  // Also in a file on a base (whose merged tables have no lines).
  const Caught based = ParseError("base = \"bihs\"\n[refine]\nevaluations = 10\n");
  EXPECT_EQ(based.where, "key refine, line 2");
  EXPECT_THAT(based.message, HasSubstr("now [polish]"));
}

TEST(EstimateBadArg, BadPredictionValues) {
  ExpectSectionErrors(
      "prediction",
      {
          {"velocity_damping = 1.5", "prediction.velocity_damping", "[0, 1]"},
          {"velocity_damping = -0.1", "prediction.velocity_damping", "[0, 1]"},
          {"velocity_damping = \"fast\"", "prediction.velocity_damping", "number"},
          {"velocity_damping = { lower_torso = 2 }", "prediction.velocity_damping.lower_torso",
           "[0, 1]"},
          {"velocity_damping = { pelvis = 0.5 }", "prediction.velocity_damping.pelvis", "pelvis"},
          {"damping = 0.5", "prediction.damping", "unknown key"},
      });
  EXPECT_THAT(ParseError("prediction = 3\n" + Strategy(kGoodSchedule, kGoodStage)).message,
              HasSubstr("table"));
}

TEST(EstimateBadArg, BadMixtureValues) {
  ExpectSectionErrors(
      "mixture",
      {
          {"fraction = 1.0\nsigma_scale = { \"BEC.rt\" = 6 }", "mixture.fraction", "[0, 1)"},
          {"fraction = -0.1", "mixture.fraction", "[0, 1)"},
          {"fraction = \"some\"", "mixture.fraction", "number"},
          {"fraction = 0.2", "mixture.sigma_scale", "needed", 1},
          {"fraction = 0.2\nsigma_scale = { \"BEC.rt\" = -6 }", "mixture.sigma_scale.BEC.rt",
           "positive", 3},
          {"fraction = 0.2\nsigma_scale = { spine = 6 }", "mixture.sigma_scale.spine", "unknown",
           3},
          {"wide_fraction = 0.2", "mixture.wide_fraction", "unknown key"},
      });
}

TEST(EstimateBadArg, BadPolishValues) {
  ExpectSectionErrors(
      "polish", {
                    {"evaluations = -1", "polish.evaluations", "[0, 1000000]"},
                    {"evaluations = 2.5", "polish.evaluations", "integer"},
                    {"step = 0", "polish.step", "positive"},
                    {"step = \"big\"", "polish.step", "number"},
                    {"carry = 1", "polish.carry", "true or false"},
                    {"starts = []", "polish.starts", "at least one"},
                    {"starts = [\"median\"]", "polish.starts", "got 'median'"},
                    {"starts = [\"best\", \"best\"]", "polish.starts", "'best' appears twice"},
                    {"starts = \"mean\"", "polish.starts", "array"},
                    {"directions = -2", "polish.directions", "[0, 1000]"},
                    {"direction_step = -1", "polish.direction_step", "positive"},
                    {"iterations = 5", "polish.iterations", "unknown key"},
                });
  EXPECT_THAT(ParseError("polish = 3\n" + Strategy(kGoodSchedule, kGoodStage)).message,
              HasSubstr("table"));
}

TEST(EstimateBadArg, BadRetryValues) {
  ExpectSectionErrors(
      "retry", {
                   {"error_ratio = 0.5", "retry.error_ratio", "at least 1"},
                   {"error_ratio = -1", "retry.error_ratio", "at least 1"},
                   {"error_ratio = nan", "retry.error_ratio", "finite"},
                   {"error_ratio = inf", "retry.error_ratio", "finite"},
                   {"error_ratio = \"high\"", "retry.error_ratio", "number"},
                   {"frames = 0", "retry.frames", "[1, 1000]"},
                   {"frames = 2.5", "retry.frames", "integer"},
                   {"sigma_scale = { \"BEC.rt\" = 0 }", "retry.sigma_scale.BEC.rt", "positive"},
                   {"sigma_scale = { spine = 6 }", "retry.sigma_scale.spine", "unknown"},
                   {"ratio = 1.5", "retry.ratio", "unknown key"},
               });
}

TEST(EstimateBadArg, BadBases) {
  Caught c = ParseError("base = \"nothing\"\n");
  EXPECT_EQ(c.source, "bad.toml");
  EXPECT_THAT(c.where, HasSubstr("key base"));
  EXPECT_THAT(c.message, HasSubstr("unknown built-in strategy 'nothing'"));
  EXPECT_THAT(c.message, HasSubstr("bihs"));
  c = ParseError("base = \"partitions\"\n");
  EXPECT_THAT(c.message, HasSubstr("unknown built-in strategy 'partitions'"));
  c = ParseError("base = 3\n");
  EXPECT_THAT(c.where, HasSubstr("key base"));
  EXPECT_THAT(c.message, HasSubstr("string"));
  const fs::path dir = testing::ScratchDir("estimate_badarg_base");
  std::ofstream(dir / "s.toml") << "base = \"missing.toml\"\n";
  c = InputErrorOf([&] { LoadStrategy(dir / "s.toml"); });
  EXPECT_EQ(c.source, (dir / "s.toml").string());
  EXPECT_THAT(c.where, HasSubstr("key base, line 1"));
  EXPECT_THAT(c.message, HasSubstr("cannot read"));
  std::ofstream(dir / "chain.toml") << "base = \"bihs_turns\"\n";
  std::ofstream(dir / "t.toml") << "base = \"chain.toml\"\n";
  c = InputErrorOf([&] { LoadStrategy(dir / "t.toml"); });
  EXPECT_THAT(c.message, HasSubstr("'chain.toml' has a base itself"));
}

TEST(EstimateBadArg, BadRestartValues) {
  const std::string groups = "\ngroups = [[\"upper_arm_left\"]]";
  ExpectSectionErrors(
      "restart",
      {
          {"samples = -1" + groups, "restart.samples", "[0, 1000000]"},
          {"samples = 1.5" + groups, "restart.samples", "integer"},
          {"keep = 0" + groups, "restart.keep", "[1, 1000]"},
          {"evaluations = -3" + groups, "restart.evaluations", "[0, 1000000]"},
          {"step = 0" + groups, "restart.step", "positive"},
          {"samples = 10", "restart.groups", "samples > 0 needs groups", 1},
          {"groups = \"arms\"", "restart.groups", "array"},
          {"groups = [[]]", "restart.groups[0]", "at least one partition"},
          {"groups = [[\"upper_arm_left\", \"elbow\"]]", "restart.groups[0][1]",
           "unknown partition or parameter 'elbow'"},
          {"groups = [[\"LS.qb + \"]]", "restart.groups[0][0]", "empty partition name"},
          {"groups = [\n  [\"head\"],\n  [\"hand\"],\n]", "restart.groups[1][0]", "'hand'", 4},
          {"tries = 5" + groups, "restart.tries", "unknown key"},
      });
}

TEST(EstimateBadArg, BadStages) {
  struct Case {
    std::string stage, key, what;
  };
  for (const Case& k : std::vector<Case>{
           {"particles = 10\nschedule = \"s\"\nsequences = [[\"hand\"]]",
            "stage[0].sequences[0][0]", "unknown partition 'hand'"},
           {"particles = 10\nschedule = \"t\"\nsequences = [[\"*\"]]", "stage[0].schedule",
            "unknown schedule 't'"},
           {"particles = 10\nsequences = [[\"*\"]]", "stage[0].sequences[0][0]", "no schedule"},
           {"schedule = \"s\"\nsequences = [[\"*\"]]", "stage[0].particles", "missing"},
           {"particles = 10\nschedule = \"s\"\nsequences = []", "stage[0].sequences", "at least"},
           {"particles = 10\nschedule = \"s\"\nsequences = [[]]", "stage[0].sequences[0]",
            "at least one step"},
           {"particles = 10\nschedule = \"s\"\nsequences = [[\"head + \"]]",
            "stage[0].sequences[0][0]", "empty partition name"},
           {"particles = 10\nschedule = \"s\"\nsequences = [[\"* + head\"]]",
            "stage[0].sequences[0][0]", "cannot be combined"},
           {"particles = 10\nschedule = \"s\"\nsequences = [[\"head\", \"head\"]]",
            "stage[0].sequences[0][1]", "twice"},
           {"particles = 10\nschedule = \"s\"\nsequences = [[\"head\"], [\"upper_arm_left\"]]",
            "stage[0].sequences[1]", "same parameters"},
           {"particles = 10\nschedule = \"s\"\nsequence = [[\"*\"]]", "stage[0].sequence",
            "unknown key"},
       }) {
    SCOPED_TRACE(k.stage);
    const Caught c = ParseError(Strategy(kGoodSchedule, k.stage));
    EXPECT_EQ(c.source, "bad.toml");
    EXPECT_THAT(c.where, HasSubstr("key " + k.key));
    EXPECT_THAT(c.message, HasSubstr(k.what));
  }
  EXPECT_THAT(ParseError("[schedule.s]\nlayers = 1\n").where, HasSubstr("key stage"));
  EXPECT_THAT(ParseError("[[stage]]\nparticles = 1\n").where, HasSubstr("key schedule"));
}

TEST(EstimateBadArg, SyntaxErrorNamesTheLine) {
  const Caught c = ParseError("strategy = \"x\"\n[schedule.s]\nlayers = = 3\n");
  EXPECT_EQ(c.source, "bad.toml");
  EXPECT_THAT(c.where, HasSubstr("line 3"));
}

TEST(EstimateBadArg, MissingFiles) {
  const fs::path dir = testing::ScratchDir("estimate_badarg_files");
  const Caught none = InputErrorOf([&] { LoadStrategy(dir / "absent.toml"); });
  EXPECT_THAT(none.source, HasSubstr("absent.toml"));
  std::ofstream(dir / "s.toml") << Strategy(kGoodSchedule, kGoodStage,
                                            "partitions = \"nowhere.toml\"");
  const Caught parts = InputErrorOf([&] { LoadStrategy(dir / "s.toml"); });
  EXPECT_THAT(parts.source, HasSubstr("s.toml"));
  EXPECT_THAT(parts.where, HasSubstr("key partitions"));
  EXPECT_THAT(parts.message, HasSubstr("nowhere.toml"));
  std::ofstream(dir / "b.toml") << Strategy(kGoodSchedule, kGoodStage,
                                            "partitions = \"builtin:nowhere.toml\"");
  const Caught shipped = InputErrorOf([&] { LoadStrategy(dir / "b.toml"); });
  EXPECT_THAT(shipped.where, HasSubstr("key partitions"));
  EXPECT_THAT(shipped.message, AllOf(HasSubstr("no built-in partitions file 'nowhere.toml'"),
                                     HasSubstr("partitions_shoulders_with_arms.toml")));
  const Caught name = InputErrorOf([&] { BuiltinStrategy("annealing"); });
  EXPECT_EQ(name.source, "strategy");
  EXPECT_THAT(name.message, HasSubstr("bihs"));
  const Caught both = ParseError(Strategy(kGoodSchedule, kGoodStage,
                                          "partitions = \"builtin\"\n[[partition]]\n"
                                          "name = \"x\"\nparameters = []\n"));
  EXPECT_THAT(both.where, HasSubstr("key partitions"));
}

TEST(EstimateBadArg, KinematicOrderIsChecked) {
  // The lower leg before its thigh: the knee would be estimated before the hip.
  const StrategyConfig c = ParseStrategy(
      Strategy(kGoodSchedule,
               "particles = 10\nschedule = \"s\"\nsequences = [[\"lower_torso + upper_torso + "
               "head + upper_arm_left + lower_arm_left + upper_arm_right + lower_arm_right\", "
               "\"lower_leg_left\", \"upper_leg_left\", \"upper_leg_right\", "
               "\"lower_leg_right\"]]"),
      "order.toml", {});
  const Caught e =
      InputErrorOf([&] { HierarchicalEstimator(c, body::ParameterSet::Tracking(), 25.0); });
  EXPECT_EQ(e.source, "order.toml");
  EXPECT_THAT(e.where, HasSubstr("key stage[0].sequences[0][1]"));
  EXPECT_THAT(e.message, HasSubstr("kinematic predecessor OSL."));
}

TEST(EstimateBadArg, PartitionedStrategiesMustCoverTheSet) {
  // The raw set names its spine axes per part: the shipped partitions leave them out.
  const Caught e = InputErrorOf([&] { MakeEstimator("ps", body::ParameterSet::Raw(), 25.0); });
  EXPECT_EQ(e.source, "builtin:partitions.toml");
  EXPECT_THAT(e.message, HasSubstr("ULW."));
  // A strategy that never estimates the head.
  const StrategyConfig c = ParseStrategy(
      Strategy(kGoodSchedule, "particles = 10\nschedule = \"s\"\nsequences = [[\"lower_torso\"]]"),
      "partial.toml", {});
  const Caught p =
      InputErrorOf([&] { HierarchicalEstimator(c, body::ParameterSet::Tracking(), 25.0); });
  EXPECT_THAT(p.message, HasSubstr("HS.qt"));
  // SIR and APF work on any set.
  EXPECT_NO_THROW(MakeEstimator("sir", body::ParameterSet::Raw(), 25.0));
}

}  // namespace
}  // namespace umbra::estimate
