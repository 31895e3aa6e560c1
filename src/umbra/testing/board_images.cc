#include "umbra/testing/board_images.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace umbra::testing {

cv::Mat RenderBoard(const camera::Camera& camera, const camera::BoardSpec& spec,
                    const BoardImageOptions& options) {
  // The board's texture: 48 px per square, the paper half a square beyond the squares.
  constexpr int kPx = 48;
  const int squares_x = spec.cols + 1, squares_y = spec.rows + 1;
  const int w = (squares_x + 1) * kPx, h = (squares_y + 1) * kPx;
  cv::Mat texture(h, w, CV_8UC1, cv::Scalar(235));
  for (int b = 0; b < squares_y; ++b)
    for (int a = 0; a < squares_x; ++a)
      if ((a + b) % 2 == 0)
        cv::rectangle(texture, cv::Rect(kPx / 2 + a * kPx, kPx / 2 + b * kPx, kPx, kPx),
                      cv::Scalar(25), cv::FILLED);
  // Texture pixel -> board coordinates (mm); pixel x covers [x - 0.5, x + 0.5], so corner
  // (0, 0), the edge between squares 0 and 1, is at texture (1.5 kPx - 0.5, 1.5 kPx - 0.5).
  const double mm = spec.square_mm / kPx;
  Eigen::Matrix3d texture_to_board;
  texture_to_board << mm, 0, -(1.5 * kPx - 0.5) * mm, 0, mm, -(1.5 * kPx - 0.5) * mm, 0, 0, 1;
  // Rendered at S times the resolution and averaged down. The ideal (undistorted) view is drawn
  // on a canvas twice the image (distortion reaches beyond the image's own ideal view).
  const int kS = std::max(1, options.supersample);
  const double ox = camera.width() / 2.0, oy = camera.height() / 2.0;
  const int cw = 2 * kS * camera.width(), ch = 2 * kS * camera.height();
  auto to_canvas = [&](double x, double y) {  // ideal pixel -> canvas pixel
    return cv::Point2f(static_cast<float>(kS * (x + ox + 0.5) - 0.5),
                       static_cast<float>(kS * (y + oy + 0.5) - 0.5));
  };
  Eigen::Matrix3d k = camera.CameraMatrix();
  Eigen::Matrix3d kc;
  kc << kS * k(0, 0), 0, kS * (k(0, 2) + ox + 0.5) - 0.5, 0, kS * k(1, 1),
      kS * (k(1, 2) + oy + 0.5) - 0.5, 0, 0, 1;
  Eigen::Matrix3d rt;
  rt.col(0) = camera.rotation().col(0);
  rt.col(1) = camera.rotation().col(1);
  rt.col(2) = camera.translation();
  const Eigen::Matrix3d hm = kc * rt * texture_to_board;
  cv::Mat hcv(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) hcv.at<double>(r, c) = hm(r, c);
  cv::Mat ideal;
  cv::warpPerspective(texture, ideal, hcv, cv::Size(cw, ch), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar(options.floor_grey));
  // Each fine pixel's undistorted position.
  const int fw = kS * camera.width(), fh = kS * camera.height();
  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<std::size_t>(fw) * fh);
  for (int v = 0; v < fh; ++v)
    for (int u = 0; u < fw; ++u)
      pixels.emplace_back(static_cast<float>((u + 0.5) / kS - 0.5),
                          static_cast<float>((v + 0.5) / kS - 0.5));
  cv::Mat kcv(3, 3, CV_64F), dist(1, 5, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) kcv.at<double>(r, c) = k(r, c);
  const camera::Distortion& d = camera.distortion();
  dist.at<double>(0) = d.k1, dist.at<double>(1) = d.k2, dist.at<double>(2) = d.p1,
  dist.at<double>(3) = d.p2, dist.at<double>(4) = d.k3;
  std::vector<cv::Point2f> undistorted;
  cv::undistortPoints(pixels, undistorted, kcv, dist, cv::noArray(), kcv,
                      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-9));
  cv::Mat map(fh, fw, CV_32FC2);
  for (int v = 0; v < fh; ++v)
    for (int u = 0; u < fw; ++u) {
      const cv::Point2f& p = undistorted[static_cast<std::size_t>(v) * fw + u];
      const cv::Point2f q = to_canvas(p.x, p.y);
      map.at<cv::Vec2f>(v, u) = cv::Vec2f(q.x, q.y);
    }
  cv::Mat fine, grey;
  cv::remap(ideal, fine, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar(options.floor_grey));
  cv::resize(fine, grey, cv::Size(camera.width(), camera.height()), 0, 0, cv::INTER_AREA);
  if (options.blur_px > 0) cv::GaussianBlur(grey, grey, cv::Size(0, 0), options.blur_px);
  cv::Mat noisy(grey.size(), CV_32F);
  std::mt19937 rng(options.seed);
  std::normal_distribution<float> noise(0.f, static_cast<float>(options.noise_grey));
  for (int v = 0; v < grey.rows; ++v)
    for (int u = 0; u < grey.cols; ++u)
      noisy.at<float>(v, u) = grey.at<std::uint8_t>(v, u) + noise(rng);
  cv::Mat out8, out;
  noisy.convertTo(out8, CV_8U);
  cv::cvtColor(out8, out, cv::COLOR_GRAY2BGR);
  return out;
}

std::vector<Eigen::Vector2d> TrueCorners(const camera::Camera& camera,
                                         const camera::BoardSpec& spec) {
  std::vector<Eigen::Vector2d> out;
  for (const auto& p : camera::BoardObjectPoints(spec)) out.push_back(camera.Project(p));
  return out;
}

}  // namespace umbra::testing
