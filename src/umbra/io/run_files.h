// The files of a tracking run's output folder that let a run be checked and resumed
// (docs/run-files.md), next to the capture format (capture.h) they refer to:
//   run.json        the settings of the run; a resume must use the same
//   checkpoint.bin  the particle set after the last finished frame (constant size)
//   estimates.bin   every frame's estimate and its error, bit for bit, appended per frame (the
//                   motion file's degrees do not round-trip radians exactly, and a resumed run
//                   must equal an uninterrupted one)
//   stats.csv       one row of diagnostics per finished frame
// Files are written atomically (util/atomic_file.h) or appended a whole record at a time, and
// nothing is rewritten whole per frame: the cost of a frame's output does not grow with the
// recording's length.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace umbra::io {

// --- run.json

// Writes the settings atomically (pretty-printed JSON, one key per line).
void WriteRunSettings(const std::filesystem::path& path, const nlohmann::json& settings);
// Reads them back. Throws InputError(path) when the file is missing or is not JSON.
nlohmann::json ReadRunSettings(const std::filesystem::path& path);
// The key of run.json holding the capture's content digest (capture_digest.h).
inline constexpr const char* kCaptureDigestKey = "capture_digest";

// Throws InputError(path, "key K") for the first key of `current` whose value differs from
// `previous`'s (a missing key counts as null), naming both values: the run cannot be resumed.
// kCaptureDigestKey is the exception to the null rule: a `previous` without it (a run of an older
// umbra) skips that check; a differing digest says that the capture changed since the run began.
void CheckSameRunSettings(const std::filesystem::path& path, const nlohmann::json& previous,
                          const nlohmann::json& current);

// --- checkpoint.bin (format version 4, the machine's byte order; little-endian on x86-64 and
// 64-bit ARM): 8 bytes "UMBRACK4"; int32 frame, dim, particles; double states[dim x particles]
// (column-major), weights[particles], errors[particles].
struct Checkpoint {
  int frame = -1;           // the last finished frame
  Eigen::MatrixXd states;   // dim x particles
  Eigen::VectorXd weights;  // particles, sum 1
  Eigen::VectorXd errors;   // particles
};

std::string EncodeCheckpoint(const Checkpoint& checkpoint);
// Throws InputError(source) for anything that is not a whole checkpoint of version 4.
Checkpoint DecodeCheckpoint(const std::string& bytes, const std::string& source);
void WriteCheckpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
Checkpoint ReadCheckpoint(const std::filesystem::path& path);

// --- checkpoint.bin of a scene run (several subjects, --appearance or --layers; format version 1,
// the machine's byte order): 8 bytes "UMBRASC1"; int32 frame, people; per person int32 name
// length, the name's bytes, int32 dim, particles, double states[dim x particles] (column-major),
// weights[particles], errors[particles]. One file holds every person's particle set, so that it
// is written once, after the last person of a frame: the frame's one commit point.
struct SceneCheckpoint {
  int frame = -1;                     // the last frame finished by every person
  std::vector<std::string> subjects;  // the tracked subjects' names, in the run's order
  std::vector<Checkpoint> people;     // their particle sets, in that order (frame = `frame`)
};

std::string EncodeSceneCheckpoint(const SceneCheckpoint& checkpoint);
// Throws InputError(source) for anything that is not a whole scene checkpoint of version 1 (and
// says so when it is a one-person run's checkpoint).
SceneCheckpoint DecodeSceneCheckpoint(const std::string& bytes, const std::string& source);
void WriteSceneCheckpoint(const std::filesystem::path& path, const SceneCheckpoint& checkpoint);
SceneCheckpoint ReadSceneCheckpoint(const std::filesystem::path& path);

// --- estimates.bin: 8 bytes "UMBRAES1", int32 dim, then one record per finished frame in frame
// order: int32 frame, double estimate_error, double pose[dim] (the estimator's parameter set,
// internal units).
struct EstimateRecord {
  int frame = 0;
  double error = 0;  // FrameResult::estimate_error (-1 when the strategy computes none)
  Eigen::VectorXd pose;
};

// Appends records; each is written and flushed whole.
class EstimateLogWriter {
 public:
  // `append` = false: truncates the file and writes the header for poses of `dim` values.
  // `append` = true: the file must exist with that dim (ReadEstimateLog checked it).
  EstimateLogWriter(const std::filesystem::path& path, int dim, bool append);
  void Write(const EstimateRecord& record);

 private:
  std::filesystem::path path_;
  int dim_;
  std::ofstream out_;
};

// The records of frames first_frame..last_frame, which the log must hold contiguously, and
// truncates the file after them (a kill may have left a later or torn record). Throws
// InputError(path) when the file is missing, of another dim, or lacks one of those frames.
// A log written backwards (the offline mode's second pass) runs from first_frame down to
// last_frame (first_frame >= last_frame).
std::vector<EstimateRecord> ReadEstimateLog(const std::filesystem::path& path, int dim,
                                            int first_frame, int last_frame, bool backward = false);

// --- stats.csv

struct FrameStats {
  int frame = 0;
  std::int64_t evaluations = 0;
  double seconds = 0;         // wall time of the frame's estimation
  double survival = 0;        // mean D/N over the layers (Eq. 4.28)
  double best_error = 0;      // lowest silhouette error of the sampled particles, pixels
  int layers = 0;             // annealing layers run
  int restarts = 0;           // limbs whose global search replaced the estimate's
  double estimate_error = 0;  // the estimate's silhouette error after polish and restarts
  bool retried = false;       // the frame was sampled a second time
  // With a self-trained motion model (thesis 6.1.2) only, as a last column: the case the frame
  // took, "no_motion", "known" or "unknown".
  std::string motion_case;
};

// The header line (without newline); `motion_case` adds that column at the end.
std::string FrameStatsHeader(bool motion_case = false);
// One row (with newline), in the header's column order (motion_case appended when not empty).
std::string FormatFrameStats(const FrameStats& stats);

// Appends rows to stats.csv; each row is written and flushed whole.
class FrameStatsWriter {
 public:
  // `append` = false: truncates the file and writes the header (with the motion_case column
  // when `motion_case`).
  FrameStatsWriter(const std::filesystem::path& path, bool append, bool motion_case = false);
  void Write(const FrameStats& stats);

 private:
  std::filesystem::path path_;
  std::ofstream out_;
};

// The rows of a stats.csv in file order. Throws InputError(path, "line N") for a missing file, a
// header that is not FrameStatsHeader (with or without motion_case) or a row that is not whole
// (TruncateFrameCsv drops torn rows first when a run resumes).
std::vector<FrameStats> ReadFrameStats(const std::filesystem::path& path);

// Keeps a per-frame CSV's header and the whole rows of frames <= last_frame (rows whose first
// field is a frame number and that have as many fields as the header), rewritten atomically:
// a resume continues after exactly the checkpoint's frame, even when a kill tore the last row.
// `backward`: the file was written from the last frame down, and the rows of frames >=
// last_frame are kept.
void TruncateFrameCsv(const std::filesystem::path& path, int last_frame, bool backward = false);

}  // namespace umbra::io
