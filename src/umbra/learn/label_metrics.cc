#include "umbra/learn/label_metrics.h"

#include <algorithm>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <set>

#include "umbra/image/image_file.h"
#include "umbra/util/error.h"

namespace umbra::learn {

LabelEvaluation EvaluateLabels(const std::vector<std::string>& truth,
                               const std::vector<std::string>& estimate, const std::string& track) {
  UMBRA_CHECK(truth.size() == estimate.size(), "truth and estimate must be frame-aligned");
  LabelEvaluation e;
  e.track = track;
  std::set<std::string> truth_classes, extra;
  for (size_t i = 0; i < truth.size(); ++i)
    if (!truth[i].empty()) truth_classes.insert(truth[i]);
  for (size_t i = 0; i < truth.size(); ++i)
    if (!truth[i].empty() && !estimate[i].empty() && estimate[i] != kUnknownLabel &&
        !truth_classes.count(estimate[i]))
      extra.insert(estimate[i]);
  e.rows.assign(truth_classes.begin(), truth_classes.end());
  e.columns = e.rows;
  e.columns.insert(e.columns.end(), extra.begin(), extra.end());
  e.columns.push_back(kUnknownLabel);
  e.confusion =
      Eigen::MatrixXi::Zero(static_cast<int>(e.rows.size()), static_cast<int>(e.columns.size()));
  auto column = [&](const std::string& l) {
    const auto it = std::find(e.columns.begin(), e.columns.end(), l);
    return it == e.columns.end() ? static_cast<int>(e.columns.size()) - 1
                                 : static_cast<int>(it - e.columns.begin());
  };
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].empty()) continue;
    const int r = column(truth[i]);
    const int c = column(estimate[i].empty() ? std::string(kUnknownLabel) : estimate[i]);
    ++e.confusion(r, c);
    ++e.frames;
    if (r == c) ++e.correct;
  }
  // Eq. 6.12 per class.
  for (int c = 0; c + 1 < static_cast<int>(e.columns.size()); ++c) {
    ClassScore s;
    s.label = e.columns[c];
    s.detections = e.confusion.col(c).sum();
    if (c < static_cast<int>(e.rows.size())) {
      s.truth_frames = e.confusion.row(c).sum();
      s.tp = e.confusion(c, c);
    }
    s.fp = s.detections - s.tp;
    s.fn = s.truth_frames - s.tp;
    e.classes.push_back(s);
  }
  return e;
}

LabelEvaluation EvaluateFrameLabels(const FrameLabels& truth, const FrameLabels& estimate,
                                    const std::string& track, const std::string& estimate_source) {
  const int tt = truth.FindTrack(track), et = estimate.FindTrack(track);
  if (tt < 0) throw InputError("--truth", "", "no label track '" + track + "'");
  if (et < 0)
    throw InputError(estimate_source, "line 1",
                     "no label track '" + track + "' (the truth has it)");
  std::vector<std::string> t, e;
  for (int i = 0; i < truth.num_frames(); ++i) {
    if (truth.labels[tt][i].empty()) continue;
    t.push_back(truth.labels[tt][i]);
    e.push_back(estimate.At(et, truth.frames[i]));
  }
  return EvaluateLabels(t, e, track);
}

std::string ConfusionTable(const LabelEvaluation& e) {
  std::string s = "| truth \\ estimate |";
  for (const auto& c : e.columns) s += " " + c + " |";
  s += "\n|---|";
  for (size_t c = 0; c < e.columns.size(); ++c) s += "---|";
  s += "\n";
  char cell[64];
  for (size_t r = 0; r < e.rows.size(); ++r) {
    s += "| " + e.rows[r] + " |";
    const int total = e.confusion.row(r).sum();
    for (int c = 0; c < e.confusion.cols(); ++c) {
      const int n = e.confusion(r, c);
      if (n == 0) {
        s += " 0 |";
      } else {
        std::snprintf(cell, sizeof cell, " %d (%.0f %%) |", n, 100.0 * n / std::max(1, total));
        s += cell;
      }
    }
    s += "\n";
  }
  return s;
}

std::string ScoreTable(const LabelEvaluation& e) {
  std::string s = "| class | frames | precision | recall |\n|---|---|---|---|\n";
  char row[256];
  for (const auto& c : e.classes) {
    std::snprintf(
        row, sizeof row, "| %s | %d | %s | %s |\n", c.label.c_str(), c.truth_frames,
        c.detections > 0 ? (std::to_string(int(100 * c.precision() + 0.5)) + " %").c_str() : "-",
        c.truth_frames > 0 ? (std::to_string(int(100 * c.recall() + 0.5)) + " %").c_str() : "-");
    s += row;
  }
  std::snprintf(row, sizeof row, "| **overall (accuracy)** | %d | | %.1f %% |\n", e.frames,
                100 * e.accuracy());
  s += row;
  return s;
}

nlohmann::json ToJson(const LabelEvaluation& e) {
  nlohmann::json j;
  j["track"] = e.track;
  j["frames"] = e.frames;
  j["correct"] = e.correct;
  j["accuracy"] = e.accuracy();
  j["rows"] = e.rows;
  j["columns"] = e.columns;
  j["confusion"] = nlohmann::json::array();
  for (int r = 0; r < e.confusion.rows(); ++r) {
    std::vector<int> row(e.confusion.cols());
    for (int c = 0; c < e.confusion.cols(); ++c) row[c] = e.confusion(r, c);
    j["confusion"].push_back(row);
  }
  j["classes"] = nlohmann::json::array();
  for (const auto& c : e.classes) {
    nlohmann::json k = {{"label", c.label},
                        {"frames", c.truth_frames},
                        {"detections", c.detections},
                        {"tp", c.tp},
                        {"fp", c.fp},
                        {"fn", c.fn}};
    k["precision"] = c.detections > 0 ? nlohmann::json(c.precision()) : nlohmann::json();
    k["recall"] = c.truth_frames > 0 ? nlohmann::json(c.recall()) : nlohmann::json();
    j["classes"].push_back(k);
  }
  return j;
}

void WriteConfusionImage(const LabelEvaluation& e, const std::filesystem::path& path) {
  constexpr int kCell = 64, kLeft = 150, kTop = 150, kMargin = 20;
  const int rows = static_cast<int>(e.rows.size()), cols = static_cast<int>(e.columns.size());
  cv::Mat img(kTop + rows * kCell + kMargin + 30, kLeft + cols * kCell + kMargin, CV_8UC3,
              cv::Scalar(255, 255, 255));
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int r = 0; r < rows; ++r) {
    const int total = std::max(1, e.confusion.row(r).sum());
    for (int c = 0; c < cols; ++c) {
      const double share = double(e.confusion(r, c)) / total;
      const int shade = static_cast<int>(255 * (1 - share));
      const cv::Rect cell(kLeft + c * kCell, kTop + r * kCell, kCell, kCell);
      cv::rectangle(img, cell, cv::Scalar(255, shade, shade), cv::FILLED);
      cv::rectangle(img, cell, cv::Scalar(180, 180, 180), 1);
      if (e.confusion(r, c) > 0) {
        const std::string text = std::to_string(int(100 * share + 0.5)) + "%";
        const cv::Scalar ink = share > 0.5 ? cv::Scalar(255, 255, 255) : cv::Scalar(0, 0, 0);
        cv::putText(img, text, {cell.x + 8, cell.y + kCell / 2 + 5}, font, 0.45, ink, 1,
                    cv::LINE_AA);
      }
    }
    cv::putText(img, e.rows[r], {8, kTop + r * kCell + kCell / 2 + 5}, font, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  // Column names, written upwards.
  for (int c = 0; c < cols; ++c) {
    cv::Mat label(kCell / 2, kTop - 10, CV_8UC3, cv::Scalar(255, 255, 255));
    cv::putText(label, e.columns[c], {2, kCell / 2 - 10}, font, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    cv::Mat up;
    cv::rotate(label, up, cv::ROTATE_90_COUNTERCLOCKWISE);
    up.copyTo(img(cv::Rect(kLeft + c * kCell + kCell / 4, 5, up.cols, up.rows)));
  }
  char caption[160];
  std::snprintf(caption, sizeof caption, "%s: accuracy %.1f %% over %d frames (rows: truth)",
                e.track.c_str(), 100 * e.accuracy(), e.frames);
  cv::putText(img, caption, {8, img.rows - 12}, font, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  image::WriteImageAtomically(path, img);
}

}  // namespace umbra::learn
