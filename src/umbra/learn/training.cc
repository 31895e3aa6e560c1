#include "umbra/learn/training.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "umbra/io/bvh.h"
#include "umbra/io/retarget.h"
#include "umbra/sim/builtin_motion.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::learn {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

bool IsBvh(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return ext == ".bvh";
}

struct Retargeted {
  io::Motion motion;
  double source_start_s = 0;
  double source_fps = 0;
};

// Retargets a BVH file, through the cache when there is one.
Retargeted RetargetBvh(const fs::path& file, const TrainingOptions& o) {
  if (!fs::exists(file)) throw InputError(file.string(), "", "no such file");
  const auto bytes = fs::file_size(file);
  fs::path cached, sidecar;
  if (!o.cache.empty()) {
    char tag[64];
    std::snprintf(tag, sizeof tag, "_%gfps_%s", o.fps, o.set.c_str());
    cached = o.cache / (file.stem().string() + tag + ".json");
    sidecar = o.cache / (file.stem().string() + tag + ".source.json");
    if (fs::exists(cached) && fs::exists(sidecar)) {
      try {
        const Json s = Json::parse(std::ifstream(sidecar));
        if (s.at("source").get<std::string>() == fs::weakly_canonical(file).string() &&
            s.at("bytes").get<std::uintmax_t>() == bytes)
          return {io::ReadMotion(cached), s.at("source_start_s").get<double>(),
                  s.at("source_fps").get<double>()};
      } catch (const std::exception&) {
        // A damaged cache entry is simply made again.
      }
    }
  }
  if (o.progress) o.progress(file.filename().string());
  const io::BvhMotion bvh = io::ReadBvh(file);
  io::RetargetOptions r;
  r.fps = o.fps;
  r.set = &body::ParameterSet::Get(o.set);
  const io::RetargetResult result = io::Retarget(bvh, file.string(), r);
  Retargeted out{result.motion, result.source_start_s, bvh.fps()};
  if (!o.cache.empty()) {
    fs::create_directories(o.cache);
    io::WriteMotion(cached, out.motion);
    const Json s = {{"source", fs::weakly_canonical(file).string()},
                    {"bytes", bytes},
                    {"source_start_s", out.source_start_s},
                    {"source_fps", out.source_fps}};
    WriteFileAtomically(sidecar, s.dump(1) + "\n");
    // The motion file stores degrees: read back what later runs will read.
    out.motion = io::ReadMotion(cached);
  }
  return out;
}

LabelledMotion Unlabelled(const std::string& name, const io::Motion& motion) {
  LabelledMotion c;
  c.name = name;
  c.motion = motion;
  for (int f = 0; f < motion.num_frames(); ++f) c.labels.frames.push_back(motion.first_frame + f);
  return c;
}

// A labels.csv in the clip table format (its header starts with "clip,").
bool IsClipTable(const fs::path& path) {
  if (!fs::exists(path)) return false;
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  return header.rfind("clip,", 0) == 0 || header.rfind(
                                              "\xEF\xBB\xBF"
                                              "clip,",
                                              0) == 0;
}

void AttachRanges(LabelledMotion& c, const std::vector<LabelRange>& ranges) {
  const FrameLabels l = RangesToFrames(ranges, c.motion.first_frame, c.motion.num_frames());
  c.labels = l;
}

}  // namespace

LabelledMotion LoadClip(const std::string& clip, const std::string& labels,
                        const TrainingOptions& options) {
  LabelledMotion c;
  if (clip.rfind("builtin:", 0) == 0) {
    sim::BuiltinMotionOptions b;
    b.fps = options.fps;
    const std::string name = clip.substr(8);
    c = Unlabelled(name, sim::MakeBuiltinMotion(name, body::Shape::MeanMale(), b));
  } else if (IsBvh(clip)) {
    const Retargeted r = RetargetBvh(clip, options);
    c = Unlabelled(fs::path(clip).stem().string(), r.motion);
    const fs::path table = fs::path(clip).parent_path() / "labels.csv";
    if (labels.empty() && IsClipTable(table)) {
      // A clip of a labelled folder: its row of the folder's clip table.
      const auto all = ReadClipLabels(table);
      const auto it = all.find(c.name);
      if (it != all.end())
        AttachRanges(c, TimedToRanges(it->second, r.motion.fps, r.source_start_s,
                                      r.motion.first_frame, r.motion.num_frames()));
    } else if (!labels.empty()) {
      // Frames of the BVH file -> times -> frames of the retargeted motion.
      std::vector<TimedLabel> timed;
      for (const auto& range : ReadLabelRanges(labels))
        timed.push_back(
            {range.track, range.label, range.first / r.source_fps, range.last / r.source_fps});
      AttachRanges(c, TimedToRanges(timed, r.motion.fps, r.source_start_s, r.motion.first_frame,
                                    r.motion.num_frames()));
    }
    return c;
  } else {
    c = Unlabelled(fs::path(clip).stem().string(), io::ReadMotion(clip));
  }
  if (!labels.empty()) {
    const FrameLabels l = ReadAnyLabels(labels);
    c.labels.tracks = l.tracks;
    c.labels.labels.assign(l.tracks.size(), {});
    for (size_t t = 0; t < l.tracks.size(); ++t)
      for (int f : c.labels.frames) c.labels.labels[t].push_back(l.At(static_cast<int>(t), f));
  }
  return c;
}

std::vector<LabelledMotion> LoadLabelledFolder(const fs::path& dir,
                                               const TrainingOptions& options) {
  if (!fs::is_directory(dir)) throw InputError(dir.string(), "", "not a folder");
  const fs::path table = dir / "labels.csv";
  if (!fs::exists(table))
    throw InputError(dir.string(), "", "no labels.csv (clip,label,first_frame_120fps,...)");
  const auto labels = ReadClipLabels(table);
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && IsBvh(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir.string(), "", "no BVH file in the folder");
  std::vector<Retargeted> motions(files.size());
  {
    std::unique_ptr<tbb::global_control> threads;
    if (options.threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      options.threads);
    tbb::parallel_for(size_t(0), files.size(),
                      [&](size_t i) { motions[i] = RetargetBvh(files[i], options); });
  }
  std::vector<LabelledMotion> out;
  for (size_t i = 0; i < files.size(); ++i) {
    const std::string name = files[i].stem().string();
    LabelledMotion c = Unlabelled(name, motions[i].motion);
    const auto it = labels.find(name);
    if (it != labels.end())
      AttachRanges(c, TimedToRanges(it->second, c.motion.fps, motions[i].source_start_s,
                                    c.motion.first_frame, c.motion.num_frames()));
    out.push_back(std::move(c));
  }
  return out;
}

SequenceLabels ToSequenceLabels(const LabelledMotion& clip) {
  SequenceLabels s;
  s.tracks = clip.labels.tracks;
  for (size_t t = 0; t < clip.labels.tracks.size(); ++t) {
    std::vector<std::string> per_frame;
    for (int f = 0; f < clip.motion.num_frames(); ++f)
      per_frame.push_back(clip.labels.At(static_cast<int>(t), clip.motion.first_frame + f));
    s.labels.push_back(per_frame);
  }
  return s;
}

GrowResult AddClip(MotionGraph& graph, const LabelledMotion& clip) {
  const SequenceLabels l = ToSequenceLabels(clip);
  return AddMotion(graph, clip.motion, clip.name, l.tracks.empty() ? nullptr : &l);
}

}  // namespace umbra::learn
