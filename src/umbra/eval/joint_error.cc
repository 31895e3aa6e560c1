#include "umbra/eval/joint_error.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "umbra/body/skeleton.h"
#include "umbra/image/image_file.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::eval {

const std::vector<std::string>& EvaluationJoints() {
  static const std::vector<std::string> joints = [] {
    std::vector<std::string> names;
    for (int i : body::kEvaluationJointPoints) names.emplace_back(body::JointPointName(i));
    return names;
  }();
  return joints;
}

ErrorSummary CompareJointTracks(const io::JointTrack& truth, const io::JointTrack& estimate,
                                const std::vector<std::string>& joints,
                                const std::string& truth_name, const std::string& estimate_name) {
  ErrorSummary s;
  s.joints = joints;
  std::vector<int> ti, ei;
  for (const auto& j : joints) {
    ti.push_back(truth.Find(j));
    ei.push_back(estimate.Find(j));
    if (ti.back() < 0) throw InputError(truth_name, "header", "no columns for joint " + j);
    if (ei.back() < 0) throw InputError(estimate_name, "header", "no columns for joint " + j);
  }
  std::map<int, int> estimate_rows;
  for (int f = 0; f < estimate.num_frames(); ++f) estimate_rows[estimate.frames[f]] = f;
  s.joint_mean_mm.assign(joints.size(), 0.0);
  double sum_sq = 0;
  for (int f = 0; f < truth.num_frames(); ++f) {
    const auto it = estimate_rows.find(truth.frames[f]);
    if (it == estimate_rows.end()) continue;
    FrameError fe{truth.frames[f], truth.times[f], 0, 0, ""};
    for (size_t j = 0; j < joints.size(); ++j) {
      const double d =
          (truth.positions[f].col(ti[j]) - estimate.positions[it->second].col(ei[j])).norm();
      fe.mean_mm += d;
      s.joint_mean_mm[j] += d;
      sum_sq += d * d;
      if (d > fe.max_mm) {
        fe.max_mm = d;
        fe.worst_joint = joints[j];
      }
    }
    fe.mean_mm /= joints.size();
    s.frames.push_back(fe);
  }
  if (s.frames.empty())
    throw InputError(estimate_name, "", "shares no frame number with " + truth_name);
  const double n = static_cast<double>(s.frames.size());
  std::vector<double> means;
  for (const auto& fe : s.frames) {
    s.mean_mm += fe.mean_mm / n;
    means.push_back(fe.mean_mm);
    if (fe.max_mm > s.max_mm) {
      s.max_mm = fe.max_mm;
      s.worst_frame = fe.frame;
    }
  }
  for (auto& m : s.joint_mean_mm) m /= n;
  std::sort(means.begin(), means.end());
  s.median_mm = means.size() % 2 ? means[means.size() / 2]
                                 : 0.5 * (means[means.size() / 2 - 1] + means[means.size() / 2]);
  s.rmse_mm = std::sqrt(sum_sq / (n * joints.size()));
  return s;
}

void WriteErrorCsv(const std::filesystem::path& path, const ErrorSummary& summary) {
  std::ostringstream out;
  const bool fits = std::any_of(summary.frames.begin(), summary.frames.end(),
                                [](const FrameError& f) { return !std::isnan(f.estimate_px); });
  out << "frame,time_s,mean_mm,max_mm,worst_joint" << (fits ? ",estimate_px,truth_px" : "") << "\n";
  char buf[128];
  for (const auto& f : summary.frames) {
    std::snprintf(buf, sizeof buf, "%d,%.6f,%.2f,%.2f,", f.frame, f.time, f.mean_mm, f.max_mm);
    out << buf << f.worst_joint;
    if (fits) {
      // An empty field for a frame without a fit.
      for (double v : {f.estimate_px, f.truth_px}) {
        out << ',';
        if (!std::isnan(v)) out << static_cast<long long>(std::llround(v));
      }
    }
    out << '\n';
  }
  WriteFileAtomically(path, out.str());
}

void WriteErrorPlot(const std::filesystem::path& path, const ErrorSummary& summary,
                    const std::string& title) {
  constexpr int kW = 900, kH = 420, kLeft = 70, kRight = 20, kTop = 40, kBottom = 50;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const double ymax = std::max(10.0, std::ceil(summary.max_mm * 1.1 / 10.0) * 10.0);
  const int n = static_cast<int>(summary.frames.size());
  auto px = [&](int i) { return kLeft + (n > 1 ? i * (kW - kLeft - kRight) / (n - 1) : 0); };
  auto py = [&](double v) {
    return kTop + static_cast<int>((1.0 - v / ymax) * (kH - kTop - kBottom));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (int k = 0; k <= 5; ++k) {
    const double v = ymax * k / 5;
    cv::line(img, {kLeft, py(v)}, {kW - kRight, py(v)}, grey, 1);
    cv::putText(img, std::to_string(static_cast<int>(v)), {8, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, black, 1, cv::LINE_AA);
  }
  cv::line(img, {kLeft, kTop}, {kLeft, kH - kBottom}, black, 1);
  cv::line(img, {kLeft, kH - kBottom}, {kW - kRight, kH - kBottom}, black, 1);
  for (int i = 0; i + 1 < n; ++i) {
    cv::line(img, {px(i), py(summary.frames[i].max_mm)},
             {px(i + 1), py(summary.frames[i + 1].max_mm)}, cv::Scalar(60, 60, 220), 2,
             cv::LINE_AA);
    cv::line(img, {px(i), py(summary.frames[i].mean_mm)},
             {px(i + 1), py(summary.frames[i + 1].mean_mm)}, cv::Scalar(200, 110, 30), 2,
             cv::LINE_AA);
  }
  if (n > 0) {
    cv::putText(img, std::to_string(summary.frames.front().frame), {kLeft - 5, kH - kBottom + 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
    cv::putText(img, std::to_string(summary.frames.back().frame),
                {kW - kRight - 30, kH - kBottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1,
                cv::LINE_AA);
  }
  cv::putText(img, "frame", {kW / 2 - 20, kH - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(img, "joint error (mm)", {8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  char legend[160];
  std::snprintf(legend, sizeof legend, "%s   mean %.1f mm (blue), max %.1f mm (red)", title.c_str(),
                summary.mean_mm, summary.max_mm);
  cv::putText(img, legend, {kLeft + 120, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  image::WriteImageAtomically(path, img);
}

nlohmann::json ToJson(const ErrorSummary& s) {
  return {{"frames", s.frames.size()}, {"mean_mm", s.mean_mm},
          {"median_mm", s.median_mm},  {"max_mm", s.max_mm},
          {"rmse_mm", s.rmse_mm},      {"worst_frame", s.worst_frame},
          {"joints", s.joints},        {"joint_mean_mm", s.joint_mean_mm}};
}

}  // namespace umbra::eval
