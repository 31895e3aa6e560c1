// The section parsers and writers of the additions to the thesis's sampler ([prediction],
// [mixture], [polish], [restart], [retry]) on their own: the defaults of an empty section, the
// round trip through the writer, and bad values named by key and line. (Through whole strategy
// files: strategy_test.cc and estimate_badarg_test.cc.)
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <sstream>
#include <type_traits>

#include "umbra/estimate/config_reader.h"
#include "umbra/estimate/mixture.h"
#include "umbra/estimate/polish.h"
#include "umbra/estimate/prediction.h"
#include "umbra/estimate/restarts.h"
#include "umbra/estimate/retry.h"
#include "umbra/util/error.h"
#include "umbra/util/toml_file.h"

namespace umbra::estimate {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

// Parses `text` (a whole file holding the section `name`) with `read`, as ParseStrategy does:
// the reader knows the partitions lower_torso and upper_arm_left.
template <typename Config>
Config ReadSection(
    const std::string& text, const std::string& name,
    const std::type_identity_t<
        std::function<Config(const config::Reader&, const config::Section&)>>& read) {
  const toml::table root = ParseTomlText(text, "section.toml");
  config::Reader reader("section.toml");
  reader.SetPartitionNames({"lower_torso", "upper_arm_left"});
  const toml::node* node = root.get(name);
  if (node == nullptr) return Config{};
  return read(reader, config::Section(reader, *node, name));
}

// The text Write...Section writes for `config`.
template <typename Config>
std::string Written(
    const Config& config,
    const std::type_identity_t<std::function<void(std::ostream&, const Config&)>>& write) {
  std::ostringstream out;
  write(out, config);
  return out.str();
}

// The InputError's "where" of reading `text`, or "" when it reads.
template <typename Config>
std::string WhereOf(
    const std::string& text, const std::string& name,
    const std::type_identity_t<
        std::function<Config(const config::Reader&, const config::Section&)>>& read) {
  try {
    ReadSection<Config>(text, name, read);
  } catch (const InputError& e) {
    EXPECT_EQ(e.source(), "section.toml");
    return e.where();
  }
  return "";
}

TEST(Sections, PolishDefaultsRoundTripAndErrors) {
  const PolishConfig empty = ReadSection<PolishConfig>("[polish]\n", "polish", ReadPolishSection);
  EXPECT_EQ(empty, PolishConfig{});
  EXPECT_EQ(empty.evaluations, 0);  // no polish unless asked for
  EXPECT_EQ(empty.step, 0.25);
  EXPECT_TRUE(empty.carry);
  EXPECT_THAT(empty.starts, ElementsAre(PolishConfig::Start::kMean));
  EXPECT_EQ(empty.directions, 0);
  EXPECT_EQ(Written(PolishConfig{}, WritePolishSection), "");  // the default writes nothing

  const PolishConfig c{
      2000, 0.5, false, {PolishConfig::Start::kPrevious, PolishConfig::Start::kMean}, 8, 1.0 / 3.0};
  const std::string text = Written(c, WritePolishSection);
  EXPECT_THAT(text, HasSubstr("[polish]\n"));
  EXPECT_EQ(ReadSection<PolishConfig>(text, "polish", ReadPolishSection), c);

  EXPECT_EQ(WhereOf<PolishConfig>("[polish]\nstep = 1\nstarts = [\"last\"]\n", "polish",
                                  ReadPolishSection),
            "key polish.starts, line 3");
  EXPECT_EQ(WhereOf<PolishConfig>("[polish]\nevaluations = -5\n", "polish", ReadPolishSection),
            "key polish.evaluations, line 2");
}

TEST(Sections, RestartDefaultsRoundTripAndErrors) {
  const RestartConfig empty =
      ReadSection<RestartConfig>("[restart]\n", "restart", ReadRestartSection);
  EXPECT_EQ(empty, RestartConfig{});
  EXPECT_EQ(empty.samples, 0);  // no restarts unless asked for
  EXPECT_EQ(empty.keep, 4);
  EXPECT_EQ(empty.evaluations, 200);
  EXPECT_EQ(Written(RestartConfig{}, WriteRestartSection), "");

  const RestartConfig c{200, 3, 150, 0.75, {{"upper_arm_left", "lower_torso + LS.qb"}, {"HS.qt"}}};
  const std::string text = Written(c, WriteRestartSection);
  EXPECT_EQ(ReadSection<RestartConfig>(text, "restart", ReadRestartSection), c);
  // Steps written without spaces read back normalised.
  EXPECT_THAT(ReadSection<RestartConfig>("[restart]\ngroups = [[\"lower_torso+LS.qb\"]]\n",
                                         "restart", ReadRestartSection)
                  .groups,
              ElementsAre(ElementsAre("lower_torso + LS.qb")));

  EXPECT_EQ(WhereOf<RestartConfig>("[restart]\nsamples = 5\ngroups = [\n  [\"head\"],\n]\n",
                                   "restart", ReadRestartSection),
            "key restart.groups[0][0], line 4");  // head is no partition of this reader
  EXPECT_EQ(WhereOf<RestartConfig>("[restart]\nsamples = 5\n", "restart", ReadRestartSection),
            "key restart.groups, line 1");
}

TEST(Sections, RetryDefaultsRoundTripAndErrors) {
  const RetryConfig empty = ReadSection<RetryConfig>("[retry]\n", "retry", ReadRetrySection);
  EXPECT_EQ(empty, RetryConfig{});
  EXPECT_EQ(empty.error_ratio, 0);  // never, unless asked for
  EXPECT_EQ(empty.frames, 10);
  EXPECT_EQ(Written(RetryConfig{}, WriteRetrySection), "");

  const RetryConfig c{1.25, 40, {{"lower_torso", 3.0}, {"BEC.rt", 6.0}}};
  EXPECT_EQ(ReadSection<RetryConfig>(Written(c, WriteRetrySection), "retry", ReadRetrySection), c);
  const RetryConfig frames_only{0, 20, {}};  // a non-default without retries still round-trips
  EXPECT_EQ(
      ReadSection<RetryConfig>(Written(frames_only, WriteRetrySection), "retry", ReadRetrySection),
      frames_only);

  EXPECT_EQ(
      WhereOf<RetryConfig>("[retry]\nframes = 3\nerror_ratio = 0.9\n", "retry", ReadRetrySection),
      "key retry.error_ratio, line 3");
  EXPECT_EQ(
      WhereOf<RetryConfig>("[retry]\nsigma_scale = { hips = 2 }\n", "retry", ReadRetrySection),
      "key retry.sigma_scale.hips, line 2");
}

TEST(Sections, MixtureDefaultsRoundTripAndErrors) {
  const MixtureConfig empty =
      ReadSection<MixtureConfig>("[mixture]\n", "mixture", ReadMixtureSection);
  EXPECT_EQ(empty, MixtureConfig{});
  EXPECT_EQ(empty.fraction, 0);  // the plain Gaussian of Eq. 4.19
  EXPECT_EQ(Written(MixtureConfig{}, WriteMixtureSection), "");

  const MixtureConfig c{0.125, {{"BEC.rt", 6.0}, {"lower_torso", 2.0}}};
  EXPECT_EQ(
      ReadSection<MixtureConfig>(Written(c, WriteMixtureSection), "mixture", ReadMixtureSection),
      c);

  EXPECT_EQ(WhereOf<MixtureConfig>("[mixture]\nfraction = 1\n", "mixture", ReadMixtureSection),
            "key mixture.fraction, line 2");
  EXPECT_EQ(WhereOf<MixtureConfig>("[mixture]\nfraction = 0.5\n", "mixture", ReadMixtureSection),
            "key mixture.sigma_scale, line 1");
}

TEST(Sections, PredictionDefaultsRoundTripAndErrors) {
  const PredictionConfig empty =
      ReadSection<PredictionConfig>("[prediction]\n", "prediction", ReadPredictionSection);
  EXPECT_EQ(empty, PredictionConfig{});
  EXPECT_TRUE(empty.velocity_damping.empty());  // the static model of 4.2
  EXPECT_EQ(Written(PredictionConfig{}, WritePredictionSection), "");

  // One number means every parameter ("*").
  EXPECT_EQ(ReadSection<PredictionConfig>("[prediction]\nvelocity_damping = 0.5\n", "prediction",
                                          ReadPredictionSection)
                .velocity_damping,
            (std::map<std::string, double>{{"*", 0.5}}));
  const PredictionConfig c{{{"*", 0.25}, {"lower_torso", 0.75}, {"BEC.rt", 1.0}}};
  EXPECT_EQ(ReadSection<PredictionConfig>(Written(c, WritePredictionSection), "prediction",
                                          ReadPredictionSection),
            c);

  EXPECT_EQ(WhereOf<PredictionConfig>("[prediction]\n\nvelocity_damping = 2\n", "prediction",
                                      ReadPredictionSection),
            "key prediction.velocity_damping, line 3");
  EXPECT_EQ(WhereOf<PredictionConfig>("[prediction]\nvelocity_damping = { arm = 0.5 }\n",
                                      "prediction", ReadPredictionSection),
            "key prediction.velocity_damping.arm, line 2");
}

TEST(Sections, ASectionMustBeATable) {
  EXPECT_EQ(WhereOf<PolishConfig>("polish = 3\n", "polish", ReadPolishSection),
            "key polish, line 1");
}

}  // namespace
}  // namespace umbra::estimate
