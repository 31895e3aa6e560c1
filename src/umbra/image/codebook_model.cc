#include "umbra/image/codebook_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "umbra/image/clip_check.h"
#include "umbra/image/mask_builder.h"
#include "umbra/util/error.h"

namespace umbra::image {
namespace {

// Fixed point: grey levels and brightness in 1/64 (v <= 255 * 64 = 16320, I_hi <= 1.5 * 441.7 *
// 64 = 42404 both fit 16 bits); the gain in 1/1024.
constexpr double kUnit = 64.0;
constexpr int64_t kGainUnit = 1024;
// Temporary codewords per pixel while training (transient objects create many).
constexpr int kTrainSlots = 16;
// Gain: a sample every kGainStep pixels in x and y, of codewords at least this bright (darker ones
// carry no usable ratio), ratios within [kGainLow, kGainHigh] in kGainBins bins.
constexpr int kGainStep = 4;
constexpr double kGainMinBrightness = 30.0;
constexpr double kGainLow = 0.75, kGainHigh = 1.33;
constexpr int kGainBins = 1160;
constexpr int kGainMinSamples = 64;

uint16_t ToFixed(double value) {
  return static_cast<uint16_t>(std::clamp(std::lround(value * kUnit), 0L, 65535L));
}

// The brightness bounds of a codeword seen within [i_min, i_max] (grey levels).
void SetBounds(CodebookModel::Test& t, double i_min, double i_max, double alpha, double beta) {
  t.low = ToFixed(alpha * i_max);
  t.high = ToFixed(std::min(beta * i_max, i_min / alpha));
  t.i_min = ToFixed(i_min);
}

// The per-frame thresholds of the integer tests.
struct Thresholds {
  int64_t gain;          // g in 1/kGainUnit
  int64_t epsilon_sq;    // (g * eps)^2, grey levels^2
  int64_t darker_sq;     // eps_s^2 * 64^2 (the bound eps_s |x| / |v| of darker samples), or 0
  double inv_gain_unit;  // kUnit / g: a sample in codeword units
};

// colordist(x, v) <= eps (Kim et al., Eq. 2): |x|^2 - <x,v>^2 / |v|^2 <= eps^2, multiplied out
// by |v|^2 so that it stays exact in integers. And I_low <= |x| / g <= I_hi, squared:
// (|x|^2 * 64^2 * 1024^2) against (g * bound)^2 with g and the bound in fixed point.
struct Sample {
  int32_t b, g, r;
  int64_t norm_sq;  // |x|^2
  int64_t scaled;   // |x|^2 << 32 (64^2 * 1024^2)
};

inline bool ColourMatches(const CodebookModel::Test& t, const Sample& x, int64_t epsilon_sq) {
  const int64_t dot = int64_t{x.b} * t.v[0] + int64_t{x.g} * t.v[1] + int64_t{x.r} * t.v[2];
  const int64_t v_sq =
      int64_t{t.v[0]} * t.v[0] + int64_t{t.v[1]} * t.v[1] + int64_t{t.v[2]} * t.v[2];
  return (x.norm_sq - epsilon_sq) * v_sq <= dot * dot;
}

// The same with the bound scaled by |x| / |v| for darker samples: colordist^2 <=
// min(g^2 eps^2, eps_s^2 |x|^2 / |v|^2), i.e. |x|^2 |v|^2 - <x,v>^2 <= min(g^2 eps^2 |v|^2,
// eps_s^2 |x|^2), in the fixed-point units of v.
inline bool ColourMatchesScaled(const CodebookModel::Test& t, const Sample& x,
                                const Thresholds& th) {
  const int64_t dot = int64_t{x.b} * t.v[0] + int64_t{x.g} * t.v[1] + int64_t{x.r} * t.v[2];
  const int64_t v_sq =
      int64_t{t.v[0]} * t.v[0] + int64_t{t.v[1]} * t.v[1] + int64_t{t.v[2]} * t.v[2];
  const int64_t bound = std::min(th.epsilon_sq * v_sq, th.darker_sq * x.norm_sq);
  return x.norm_sq * v_sq - dot * dot <= bound;
}

inline bool BrightnessMatches(const CodebookModel::Test& t, const Sample& x, int64_t gain) {
  const int64_t low = gain * t.low, high = gain * t.high;
  return x.scaled >= low * low && x.scaled <= high * high;
}

inline bool Matches(const CodebookModel::Test& t, const Sample& x, const Thresholds& th) {
  if (!BrightnessMatches(t, x, th.gain)) return false;
  return th.darker_sq > 0 ? ColourMatchesScaled(t, x, th) : ColourMatches(t, x, th.epsilon_sq);
}

// Kim's update of a matched codeword with the (gain-corrected) sample: running mean of v, the
// brightness range widened, f and q.
void Update(CodebookModel::Test& t, CodebookModel::Record& r, const Sample& x, const Thresholds& th,
            int frame, double alpha, double beta) {
  const double f = r.f;
  const double s = th.inv_gain_unit;
  const double xs[3] = {x.b * s, x.g * s, x.r * s};
  for (int c = 0; c < 3; ++c)
    t.v[c] = static_cast<uint16_t>(
        std::clamp(std::lround((f * t.v[c] + xs[c]) / (f + 1.0)), 0L, 65535L));
  const uint16_t i = static_cast<uint16_t>(
      std::min(65535L, std::lround(std::sqrt(static_cast<double>(x.norm_sq)) * s)));
  r.i_min = std::min(r.i_min, i);
  r.i_max = std::max(r.i_max, i);
  SetBounds(t, r.i_min / kUnit, r.i_max / kUnit, alpha, beta);
  if (r.f < std::numeric_limits<uint32_t>::max()) ++r.f;
  r.q = frame;
}

// A new codeword holding only the sample.
void Create(CodebookModel::Test& t, CodebookModel::Record& r, const Sample& x, const Thresholds& th,
            int frame, double alpha, double beta) {
  const double s = th.inv_gain_unit;
  t.v[0] = static_cast<uint16_t>(std::lround(x.b * s));
  t.v[1] = static_cast<uint16_t>(std::lround(x.g * s));
  t.v[2] = static_cast<uint16_t>(std::lround(x.r * s));
  const uint16_t i = static_cast<uint16_t>(
      std::min(65535L, std::lround(std::sqrt(static_cast<double>(x.norm_sq)) * s)));
  r.i_min = r.i_max = i;
  SetBounds(t, i / kUnit, i / kUnit, alpha, beta);
  r.f = 1;
  r.p = r.q = frame;
}

// Whether `s` matches a trained codeword at one of the 8 neighbours of (x, y) (`counts`: their
// numbers of trained codewords; absorbed ones are left out, so that absorbing stays per pixel).
bool MatchesANeighbour(const std::vector<CodebookModel::Test>& tests,
                       const std::vector<uint8_t>& counts, int width, int height, const Sample& s,
                       const Thresholds& th, int x, int y) {
  const size_t pixels = static_cast<size_t>(width) * height;
  for (int dy = -1; dy <= 1; ++dy) {
    const int yy = y + dy;
    if (yy < 0 || yy >= height) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      const int xx = x + dx;
      if ((dx == 0 && dy == 0) || xx < 0 || xx >= width) continue;
      const size_t q = static_cast<size_t>(yy) * width + xx;
      for (int k = 0; k < counts[q]; ++k)
        if (Matches(tests[k * pixels + q], s, th)) return true;
    }
  }
  return false;
}

void CheckOptions(const CodebookModel::Options& o) {
  auto fail = [](const std::string& key, const std::string& what) {
    throw InputError("codebook", "option " + key, what);
  };
  if (!(o.epsilon_train > 0 && o.epsilon_train < 442))
    fail("epsilon_train", "expected 0 < eps < 442");
  if (!(o.epsilon_detect > 0 && o.epsilon_detect < 442))
    fail("epsilon_detect", "expected 0 < eps < 442");
  if (!(o.epsilon_shadow > 0 && o.epsilon_shadow < 442))
    fail("epsilon_shadow", "expected 0 < eps < 442");
  if (!(o.alpha > 0 && o.alpha < 1)) fail("alpha", "expected 0 < alpha < 1");
  if (!(o.beta >= 1 && o.beta <= 1.5)) fail("beta", "expected 1 <= beta <= 1.5");
  if (o.max_codewords < 2 || o.max_codewords > 15) fail("max_codewords", "expected 2..15");
  if (o.cache_codewords < 1 || o.cache_codewords > 15) fail("cache_codewords", "expected 1..15");
  if (o.absorb_frames < 1) fail("absorb_frames", "expected >= 1");
  if (o.cache_frames < 1) fail("cache_frames", "expected >= 1");
  if (o.delete_frames < 1) fail("delete_frames", "expected >= 1");
}

}  // namespace

CodebookModel::CodebookModel(const Options& options) : options_(options) { CheckOptions(options); }

int CodebookModel::NumCodewords(int x, int y) const {
  return num_model_.at(static_cast<size_t>(y) * width_ + x);
}
int CodebookModel::NumTrainedCodewords(int x, int y) const {
  return num_trained_.at(static_cast<size_t>(y) * width_ + x);
}
int CodebookModel::NumCacheCodewords(int x, int y) const {
  return num_cache_.at(static_cast<size_t>(y) * width_ + x);
}

void CodebookModel::Train(const std::vector<cv::Mat>& frames, const std::string& source) {
  internal::CheckEmptySceneClip(frames, source);
  const cv::Mat& first = frames[0];
  width_ = first.cols;
  height_ = first.rows;
  num_pixels_ = static_cast<size_t>(width_) * height_;
  const int km = options_.max_codewords, kh = options_.cache_codewords;
  model_test_.assign(km * num_pixels_, Test{});
  model_record_.assign(km * num_pixels_, Record{});
  cache_test_.assign(kh * num_pixels_, Test{});
  cache_record_.assign(kh * num_pixels_, Record{});
  num_model_.assign(num_pixels_, 0);
  num_trained_.assign(num_pixels_, 0);
  num_cache_.assign(num_pixels_, 0);
  background_.create(height_, width_, CV_32FC3);
  any_segmented_ = false;

  // Kim et al., Algorithm "codebook construction", per pixel over the clip (t = 1..N).
  struct Word {
    double v[3];
    double i_min, i_max, f;
    int lambda, p, q;
  };
  const int n = static_cast<int>(frames.size());
  const double eps_sq = options_.epsilon_train * options_.epsilon_train;
  const double alpha = options_.alpha, beta = options_.beta;
  std::array<Word, kTrainSlots> words;
  std::array<int, kTrainSlots> order;
  for (int y = 0; y < height_; ++y) {
    for (int x = 0; x < width_; ++x) {
      int count = 0;
      for (int t = 1; t <= n; ++t) {
        const uint8_t* px = frames[t - 1].ptr<uint8_t>(y) + 3 * x;
        const double xb = px[0], xg = px[1], xr = px[2];
        const double norm_sq = xb * xb + xg * xg + xr * xr, i = std::sqrt(norm_sq);
        int m = -1;
        for (int k = 0; k < count && m < 0; ++k) {
          const Word& w = words[k];
          const double low = alpha * w.i_max, high = std::min(beta * w.i_max, w.i_min / alpha);
          if (i < low || i > high) continue;
          const double dot = xb * w.v[0] + xg * w.v[1] + xr * w.v[2];
          const double v_sq = w.v[0] * w.v[0] + w.v[1] * w.v[1] + w.v[2] * w.v[2];
          const double colordist_sq = v_sq > 0 ? norm_sq - dot * dot / v_sq : norm_sq;
          if (colordist_sq <= eps_sq) m = k;
        }
        if (m >= 0) {
          Word& w = words[m];
          for (int c = 0; c < 3; ++c) w.v[c] = (w.f * w.v[c] + px[c]) / (w.f + 1);
          w.i_min = std::min(w.i_min, i);
          w.i_max = std::max(w.i_max, i);
          w.f += 1;
          w.lambda = std::max(w.lambda, t - w.q);
          w.q = t;
          continue;
        }
        // A new codeword; with every slot taken, it replaces the one unseen for longest (the
        // largest MNRL so far), which the temporal filter would drop first.
        int slot = count;
        if (count == kTrainSlots) {
          slot = 0;
          for (int k = 1; k < count; ++k)
            if (std::max(words[k].lambda, t - words[k].q) >
                std::max(words[slot].lambda, t - words[slot].q))
              slot = k;
        } else {
          ++count;
        }
        words[slot] = {{xb, xg, xr}, i, i, 1.0, t - 1, t, t};
      }
      // Wrap the MNRL around the clip, then the temporal filter lambda <= N/2 (T_M).
      int kept = 0;
      for (int k = 0; k < count; ++k) {
        Word& w = words[k];
        w.lambda = std::max(w.lambda, n - w.q + w.p - 1);
        if (2 * w.lambda <= n) order[kept++] = k;
      }
      if (kept == 0) {  // nothing steady: keep the most frequent rather than no model at all
        order[0] = 0;
        for (int k = 1; k < count; ++k)
          if (words[k].f > words[order[0]].f) order[0] = k;
        kept = 1;
      }
      // Most frequent first: the usual match is found by the first test.
      std::stable_sort(order.begin(), order.begin() + kept,
                       [&](int a, int b) { return words[a].f > words[b].f; });
      kept = std::min(kept, km - 1);
      const size_t pixel = static_cast<size_t>(y) * width_ + x;
      for (int j = 0; j < kept; ++j) {
        const Word& w = words[order[j]];
        Test& t = model_test_[Slot(j, pixel)];
        Record& r = model_record_[Slot(j, pixel)];
        for (int c = 0; c < 3; ++c) t.v[c] = ToFixed(w.v[c]);
        r.i_min = ToFixed(w.i_min);
        r.i_max = ToFixed(w.i_max);
        SetBounds(t, w.i_min, w.i_max, alpha, beta);
        r.f = static_cast<uint32_t>(w.f);
        r.p = 0;
        r.q = 0;
      }
      const Word& best = words[order[0]];
      background_.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>(best.v[0]), static_cast<float>(best.v[1]),
                    static_cast<float>(best.v[2]));
      num_model_[pixel] = static_cast<uint8_t>(kept);
      num_trained_[pixel] = static_cast<uint8_t>(kept);
    }
  }
}

double CodebookModel::EstimateGain(const cv::Mat& frame) const {
  std::vector<int> histogram(kGainBins, 0);
  int samples = 0;
  const int64_t eps_sq = std::llround(options_.epsilon_detect * options_.epsilon_detect);
  const double min_v_sq = kGainMinBrightness * kGainMinBrightness * kUnit * kUnit;
  for (int y = kGainStep / 2; y < height_; y += kGainStep) {
    const uint8_t* row = frame.ptr<uint8_t>(y);
    for (int x = kGainStep / 2; x < width_; x += kGainStep) {
      const size_t pixel = static_cast<size_t>(y) * width_ + x;
      if (num_model_[pixel] == 0) continue;
      const Test& t = model_test_[Slot(0, pixel)];
      const double v_sq = static_cast<double>(int64_t{t.v[0]} * t.v[0] + int64_t{t.v[1]} * t.v[1] +
                                              int64_t{t.v[2]} * t.v[2]);
      if (v_sq < min_v_sq) continue;
      Sample s{row[3 * x], row[3 * x + 1], row[3 * x + 2], 0, 0};
      s.norm_sq = int64_t{s.b} * s.b + int64_t{s.g} * s.g + int64_t{s.r} * s.r;
      if (!ColourMatches(t, s, eps_sq)) continue;
      const double ratio = std::sqrt(s.norm_sq * kUnit * kUnit / v_sq);
      if (ratio < kGainLow || ratio >= kGainHigh) continue;
      ++histogram[static_cast<int>((ratio - kGainLow) / (kGainHigh - kGainLow) * kGainBins)];
      ++samples;
    }
  }
  if (samples < kGainMinSamples) return 1.0;
  int below = 0;
  for (int b = 0; b < kGainBins; ++b) {
    below += histogram[b];
    if (2 * below >= samples) return kGainLow + (b + 0.5) * (kGainHigh - kGainLow) / kGainBins;
  }
  return 1.0;
}

Mask CodebookModel::Segment(const cv::Mat& frame, int frame_index, Stats* stats,
                            const std::string& source) {
  if (!trained()) throw InputError(source, "", "codebook model used before training");
  if (frame.type() != CV_8UC3 || frame.cols != width_ || frame.rows != height_)
    throw InputError(source, "frame " + std::to_string(frame_index),
                     "is " + internal::DescribeFrame(frame) + "; expected BGR " +
                         std::to_string(width_) + "x" + std::to_string(height_) +
                         " CV_8UC3 like the background clip");
  const bool layered = options_.layered, adapt = options_.adapt;
  if ((layered || adapt) && any_segmented_ && frame_index <= last_index_)
    throw InputError(source, "frame " + std::to_string(frame_index),
                     "the codebook's layered update needs increasing frame numbers, got " +
                         std::to_string(frame_index) + " after " + std::to_string(last_index_) +
                         "; train again to start over");
  any_segmented_ = true;
  last_index_ = frame_index;

  Stats st;
  st.gain = options_.compensate_gain ? EstimateGain(frame) : 1.0;
  Thresholds th;
  th.gain = std::llround(st.gain * kGainUnit);
  const double g = static_cast<double>(th.gain) / kGainUnit;
  th.epsilon_sq = std::llround(options_.epsilon_detect * options_.epsilon_detect * g * g);
  th.darker_sq =
      options_.scale_darker
          ? std::llround(options_.epsilon_shadow * options_.epsilon_shadow * kUnit * kUnit)
          : 0;
  th.inv_gain_unit = kUnit / g;
  const double alpha = options_.alpha, beta = options_.beta;
  const int km = options_.max_codewords, kh = options_.cache_codewords;
  const int t_now = frame_index;
  // Highlights: |x| / g > I_max = I_low / alpha, as (|x|^2 << 32) * alpha^2 > (g * I_low)^2.
  const double alpha_sq = alpha * alpha;

  MaskBuilder out(width_, height_, 4 * static_cast<size_t>(height_));
  for (int y = 0; y < height_; ++y) {
    const uint8_t* row = frame.ptr<uint8_t>(y);
    const size_t row_pixel = static_cast<size_t>(y) * width_;
    int run_start = -1;
    for (int x = 0; x < width_; ++x) {
      const size_t pixel = row_pixel + x;
      Sample s{row[3 * x], row[3 * x + 1], row[3 * x + 2], 0, 0};
      s.norm_sq = int64_t{s.b} * s.b + int64_t{s.g} * s.g + int64_t{s.r} * s.r;
      s.scaled = s.norm_sq << 32;
      int nm = num_model_[pixel];
      const int nt = num_trained_[pixel];
      // T_delete: absorbed codewords unseen for too long leave M (trained ones stay).
      if (layered && nm > nt) {
        for (int k = nt; k < nm;) {
          if (t_now - model_record_[Slot(k, pixel)].q > options_.delete_frames) {
            --nm;
            model_test_[Slot(k, pixel)] = model_test_[Slot(nm, pixel)];
            model_record_[Slot(k, pixel)] = model_record_[Slot(nm, pixel)];
          } else {
            ++k;
          }
        }
        num_model_[pixel] = static_cast<uint8_t>(nm);
      }
      int matched = -1;
      for (int k = 0; k < nm; ++k)
        if (Matches(model_test_[Slot(k, pixel)], s, th)) {
          matched = k;
          break;
        }
      // The codewords of the 8 neighbours: a camera that moved by a pixel between the empty
      // scene and the recording turns every sharp edge into a line of foreground otherwise.
      if (matched < 0 && options_.neighbours &&
          MatchesANeighbour(model_test_, num_trained_, width_, height_, s, th, x, y)) {
        if (run_start >= 0) {
          out.Append(run_start, x);
          run_start = -1;
        }
        continue;
      }
      if (matched >= 0) {
        if (run_start >= 0) {
          out.Append(run_start, x);
          run_start = -1;
        }
        Test& t = model_test_[Slot(matched, pixel)];
        const int64_t i_min = th.gain * t.i_min;
        if (s.scaled < i_min * i_min) {
          ++st.shadow;
        } else {
          const double low = static_cast<double>(th.gain * t.low);
          if (static_cast<double>(s.scaled) * alpha_sq > low * low) ++st.highlight;
        }
        if (adapt)
          Update(t, model_record_[Slot(matched, pixel)], s, th, t_now, alpha, beta);
        else if (matched >= nt)
          model_record_[Slot(matched, pixel)].q = t_now;  // T_delete counts from here
        continue;
      }
      ++st.foreground;
      if (run_start < 0) run_start = x;
      if (!layered) continue;

      // The cache H (Kim et al., layered model): forget what was unseen for T_H frames, then
      // match or add; a codeword present for T_add frames moves into M.
      int nh = num_cache_[pixel];
      for (int j = 0; j < nh;) {
        if (t_now - cache_record_[Slot(j, pixel)].q > options_.cache_frames) {
          --nh;
          cache_test_[Slot(j, pixel)] = cache_test_[Slot(nh, pixel)];
          cache_record_[Slot(j, pixel)] = cache_record_[Slot(nh, pixel)];
        } else {
          ++j;
        }
      }
      int hit = -1;
      for (int j = 0; j < nh; ++j)
        if (Matches(cache_test_[Slot(j, pixel)], s, th)) {
          hit = j;
          break;
        }
      if (hit >= 0) {
        Test& ht = cache_test_[Slot(hit, pixel)];
        Record& hr = cache_record_[Slot(hit, pixel)];
        Update(ht, hr, s, th, t_now, alpha, beta);
        if (t_now - hr.p >= options_.absorb_frames) {
          int slot = nm;
          if (nm < km) {
            ++nm;
          } else {  // M is full: replace the absorbed codeword seen least recently
            slot = nt;
            for (int k = nt + 1; k < nm; ++k)
              if (model_record_[Slot(k, pixel)].q < model_record_[Slot(slot, pixel)].q) slot = k;
          }
          model_test_[Slot(slot, pixel)] = ht;
          model_record_[Slot(slot, pixel)] = hr;
          num_model_[pixel] = static_cast<uint8_t>(nm);
          --nh;
          cache_test_[Slot(hit, pixel)] = cache_test_[Slot(nh, pixel)];
          cache_record_[Slot(hit, pixel)] = cache_record_[Slot(nh, pixel)];
          ++st.absorbed;
        }
      } else {
        int slot = nh;
        if (nh < kh) {
          ++nh;
        } else {  // the cache is full: replace its least recently seen codeword
          slot = 0;
          for (int j = 1; j < nh; ++j)
            if (cache_record_[Slot(j, pixel)].q < cache_record_[Slot(slot, pixel)].q) slot = j;
        }
        Create(cache_test_[Slot(slot, pixel)], cache_record_[Slot(slot, pixel)], s, th, t_now,
               alpha, beta);
      }
      num_cache_[pixel] = static_cast<uint8_t>(nh);
    }
    if (run_start >= 0) out.Append(run_start, width_);
    out.EndRow();
  }
  if (stats) *stats = st;
  return out.Finish();
}

}  // namespace umbra::image
