#include "umbra/track/tracker.h"

#include <tbb/global_control.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "umbra/body/kinematics.h"
#include "umbra/image/mask.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/io/retarget.h"
#include "umbra/observe/silhouette_error.h"
#include "umbra/track/foreground.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr char kCheckpointMagic[8] = {'U', 'M', 'B', 'R', 'A', 'C', 'K', '3'};
const char* kStatsHeader =
    "frame,evaluations,seconds,survival,best_error,layers,restarts,estimate_error,retried";

// Writes `bytes` to `path` through a temporary file and a rename, so a kill never leaves a
// half-written file behind.
void WriteAtomically(const fs::path& path, const std::string& bytes) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) throw InputError(tmp.string(), "", "write failed (disk full?)");
  }
  fs::rename(tmp, path);
}

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The particle set after the last finished frame and every estimate so far with its error, bit
// for bit (the motion file's degrees do not round-trip radians exactly, and a resumed run must
// equal an uninterrupted one).
struct Checkpoint {
  int frame = -1;
  estimate::ParticleSet particles;
  std::vector<Eigen::VectorXd> poses;
  std::vector<double> errors;  // FrameResult::estimate_error per frame
};

std::string EncodeCheckpoint(int frame, const estimate::ParticleSet& p,
                             const std::vector<Eigen::VectorXd>& poses,
                             const std::vector<double>& errors) {
  UMBRA_CHECK(errors.size() == poses.size(), "one estimate error per estimate");
  std::string out(kCheckpointMagic, 8);
  auto put = [&](const void* data, size_t n) { out.append(static_cast<const char*>(data), n); };
  const int32_t header[4] = {frame, p.dim(), p.size(), static_cast<int32_t>(poses.size())};
  put(header, sizeof header);
  put(p.states().data(), sizeof(double) * p.states().size());
  put(p.weights().data(), sizeof(double) * p.weights().size());
  put(p.errors().data(), sizeof(double) * p.errors().size());
  for (const auto& pose : poses) {
    UMBRA_CHECK(pose.size() == p.dim(), "estimate and particle dimensions differ");
    put(pose.data(), sizeof(double) * pose.size());
  }
  put(errors.data(), sizeof(double) * errors.size());
  return out;
}

Checkpoint DecodeCheckpoint(const fs::path& path) {
  const std::string bytes = ReadAll(path);
  Checkpoint c;
  int32_t header[4];
  if (bytes.size() < 8 + sizeof header || bytes.compare(0, 8, kCheckpointMagic, 8) != 0)
    throw InputError(path.string(), "", "not an umbra checkpoint (version 3); cannot resume");
  std::memcpy(header, bytes.data() + 8, sizeof header);
  const int dim = header[1], n = header[2], frames = header[3];
  const size_t need = 8 + sizeof header +
                      sizeof(double) * (static_cast<size_t>(dim) * n + 2 * n +
                                        static_cast<size_t>(dim + 1) * frames);
  if (dim <= 0 || n <= 0 || frames <= 0 || bytes.size() != need)
    throw InputError(path.string(), "", "truncated checkpoint; cannot resume");
  c.frame = header[0];
  c.particles.Resize(dim, n);
  const char* p = bytes.data() + 8 + sizeof header;
  std::memcpy(c.particles.states().data(), p, sizeof(double) * dim * n);
  p += sizeof(double) * dim * n;
  std::memcpy(c.particles.weights().data(), p, sizeof(double) * n);
  p += sizeof(double) * n;
  std::memcpy(c.particles.errors().data(), p, sizeof(double) * n);
  p += sizeof(double) * n;
  for (int f = 0; f < frames; ++f, p += sizeof(double) * dim) {
    c.poses.emplace_back(dim);
    std::memcpy(c.poses.back().data(), p, sizeof(double) * dim);
  }
  c.errors.resize(frames);
  std::memcpy(c.errors.data(), p, sizeof(double) * frames);
  return c;
}

// Keeps the header and the rows whose first column (frame) is <= last_frame.
void TruncateCsv(const fs::path& path, int last_frame) {
  std::ifstream in(path);
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (header || (!line.empty() && std::stoi(line) <= last_frame)) kept += line + "\n";
    header = false;
  }
  in.close();
  WriteAtomically(path, kept);
}

Json RunSettings(const io::Capture& capture, const TrackOptions& o, int start, int count,
                 const std::vector<std::string>& cameras) {
  Json j;
  j["capture"] = fs::absolute(capture.root).lexically_normal().string();
  j["strategy"] = o.strategy;
  j["set"] = o.set;
  j["cameras"] = cameras;
  j["start"] = start;
  j["frames"] = count;
  j["seed"] = o.seed;
  j["budget"] = o.budget;
  j["refine"] = o.refine;
  j["detail_px"] = o.detail_px;
  return j;
}

}  // namespace

TrackSummary Track(const io::Capture& capture, const fs::path& out, const TrackOptions& options,
                   const std::function<void(const FrameReport&)>& progress) {
  // --- Everything that can be refused is checked before any work starts.
  io::ValidateOptions validate;
  validate.cameras = options.cameras;
  io::ValidateCapture(capture, validate);
  const body::ParameterSet& set = body::ParameterSet::Get(options.set);
  if (capture.subjects.empty() || !capture.subjects[0].shape)
    throw InputError(capture.Resolve("capture.toml").string(), "key subjects",
                     "no subject shape to track");
  const io::CaptureSubject& subject = capture.subjects[0];
  const body::ParameterSet& initial_set =
      body::ParameterSet::Get(subject.initial_set, "subjects.initial_pose.set");
  if (subject.initial_values.size() != initial_set.size())
    throw InputError(capture.Resolve("capture.toml").string(), "key subjects.initial_pose",
                     "expected " + std::to_string(initial_set.size()) + " values");
  Eigen::VectorXd pose =
      initial_set.ConvertTo(io::PoseFromFileUnits(initial_set, subject.initial_values), set);
  set.Clamp(pose);

  std::vector<std::string> names = options.cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  std::vector<int> camera_index;
  for (const auto& n : names) camera_index.push_back(capture.FindCamera(n));
  const camera::Rig rig = capture.rig.Subset(names, "--cameras");
  // The foreground: binary images, silhouettes, or a background model per camera (trained
  // here, before any tracking).
  ForegroundSource foreground(capture, camera_index);

  const int start = options.start < 0 ? capture.first_frame : options.start;
  const int end_of_capture = capture.first_frame + capture.frame_count;
  if (start < capture.first_frame || start >= end_of_capture)
    throw InputError("--start", "",
                     "frame " + std::to_string(start) + " is outside the capture's frames " +
                         std::to_string(capture.first_frame) + ".." +
                         std::to_string(end_of_capture - 1));
  const int count = options.frames < 0 ? end_of_capture - start
                                       : std::min(options.frames, end_of_capture - start);
  if (count <= 0) throw InputError("--frames", "", "expected at least one frame");
  auto estimator_options = estimate::EstimatorOptions{};
  estimator_options.budget = options.budget;
  estimator_options.refine = options.refine;
  auto estimator = estimate::MakeEstimator(options.strategy, set, capture.fps, estimator_options);

  fs::create_directories(out);
  const Json settings = RunSettings(capture, options, start, count, names);
  io::Motion motion;
  motion.set = &set;
  motion.fps = capture.fps;
  motion.first_frame = start;
  motion.shape = *subject.shape;
  int next = start;
  std::vector<double> errors;  // FrameResult::estimate_error per finished frame
  TrackSummary summary;
  summary.out = out;
  if (options.resume && fs::exists(out / "checkpoint.bin")) {
    if (!fs::exists(out / "run.json"))
      throw InputError((out / "run.json").string(), "", "missing; cannot resume");
    const Json previous = Json::parse(ReadAll(out / "run.json"));
    for (const auto& [key, value] : settings.items())
      if (previous.value(key, Json()) != value)
        throw InputError((out / "run.json").string(), "key " + key,
                         "the earlier run used " + previous.value(key, Json()).dump() +
                             ", this one " + value.dump() + "; cannot resume");
    const Checkpoint c = DecodeCheckpoint(out / "checkpoint.bin");
    if (c.particles.dim() != set.size())
      throw InputError((out / "checkpoint.bin").string(), "", "dimension does not match the set");
    const int finished = c.frame - start + 1;
    if (finished <= 0 || static_cast<int>(c.poses.size()) != finished)
      throw InputError((out / "checkpoint.bin").string(), "",
                       "does not hold the estimates of frames " + std::to_string(start) + ".." +
                           std::to_string(c.frame) + "; cannot resume");
    motion.poses = c.poses;
    TruncateCsv(out / "joints.csv", c.frame);
    TruncateCsv(out / "stats.csv", c.frame);
    estimator->SetParticles(c.particles);
    estimator->SetHistory(c.poses);        // the velocity prediction's last estimates
    estimator->SetErrorHistory(c.errors);  // and [retry]'s last errors
    errors = c.errors;
    next = c.frame + 1;
    summary.resumed_frames = finished;
  } else {
    WriteAtomically(out / "run.json", settings.dump(1) + "\n");
    std::ofstream(out / "stats.csv", std::ios::trunc) << kStatsHeader << "\n";
    io::JointTrackWriter(out / "joints.csv", io::UmbraJointNames());
    fs::remove(out / "checkpoint.bin");
    estimator->Initialize(pose);
  }

  // --- The run.
  std::unique_ptr<tbb::global_control> threads;
  if (options.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    options.threads);
  const body::BodyModel model(motion.shape);
  observe::SilhouetteError evaluator(model, set, rig, options.detail_px);
  io::JointTrackWriter joints(out / "joints.csv", io::UmbraJointNames(), /*append=*/true);
  std::ofstream stats(out / "stats.csv", std::ios::app);
  body::PoseState state(model);
  for (int frame = next; frame < start + count; ++frame) {
    evaluator.SetFrame(foreground.Read(frame));
    const estimate::FrameResult r = estimator->Step(evaluator, frame, options.seed);
    motion.poses.push_back(r.estimate);
    errors.push_back(r.estimate_error);

    state.Update(set.ToAngles(r.estimate));
    const auto points = state.JointPoints();
    Eigen::Matrix3Xd m(3, points.size());
    for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
    joints.Write(frame, frame / capture.fps, m);
    char row[256];
    std::snprintf(row, sizeof row, "%d,%lld,%.4f,%.4f,%.1f,%d,%d,%.1f,%d\n", frame,
                  static_cast<long long>(r.evaluations), r.seconds, r.survival_mean, r.best_error,
                  r.layers, r.restarts, r.estimate_error, r.retried ? 1 : 0);
    stats << row;
    stats.flush();
    io::WriteMotion(out / "motion.json.tmp", motion);
    fs::rename(out / "motion.json.tmp", out / "motion.json");
    WriteAtomically(out / "checkpoint.bin",
                    EncodeCheckpoint(frame, estimator->particles(), motion.poses, errors));

    summary.seconds += r.seconds;
    summary.evaluations += r.evaluations;
    summary.restarts += r.restarts;
    summary.retries += r.retried ? 1 : 0;
    if (progress) progress({frame, frame - start + 1, count, r});
  }
  summary.frames = count;
  io::WriteBvh(out / "motion.bvh", io::MotionToBvh(motion));
  return summary;
}

}  // namespace umbra::track
