#include "umbra/experiment/activities.h"

#include <set>
#include <sstream>

#include "umbra/learn/training.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::experiment {
namespace {

namespace fs = std::filesystem;

// The first track's true labels of a clip, per frame.
std::vector<std::string> Truth(const learn::LabelledMotion& c, const std::string& track) {
  const int t = c.labels.FindTrack(track);
  std::vector<std::string> out(c.motion.num_frames());
  if (t >= 0)
    for (int f = 0; f < c.motion.num_frames(); ++f)
      out[f] = c.labels.At(t, c.motion.first_frame + f);
  return out;
}

std::set<std::string> Classes(const learn::LabelledMotion& c, const std::string& track) {
  std::set<std::string> s;
  for (const auto& l : Truth(c, track))
    if (!l.empty()) s.insert(l);
  return s;
}

learn::MotionGraph BuildGraph(const std::vector<const learn::LabelledMotion*>& clips,
                              const ActivitiesOptions& o) {
  learn::GraphSettings s;
  s.eps_sn_mm = o.eps_sn_mm;
  learn::MotionGraph g(s);
  for (const auto* c : clips) learn::AddClip(g, *c);
  return g;
}

}  // namespace

ActivitiesResult RunActivities(const ActivitiesOptions& o) {
  fs::create_directories(o.out / "labels");
  fs::create_directories(o.out / "truth");
  learn::TrainingOptions t;
  t.fps = o.fps;
  t.cache = o.cache.empty() ? o.out / "motions" : o.cache;
  t.threads = o.threads;
  t.progress = [&](const std::string& clip) {
    if (o.progress) o.progress("retargeting " + clip);
  };
  const std::vector<learn::LabelledMotion> train = learn::LoadLabelledFolder(o.train, t);
  std::vector<learn::LabelledMotion> test;
  if (!o.test.empty()) test = learn::LoadLabelledFolder(o.test, t);
  std::string track = learn::kDefaultTrack;
  for (const auto& c : train)
    if (!c.labels.tracks.empty()) {
      track = c.labels.tracks[0];
      break;
    }

  ActivitiesResult r;
  r.mode = o.test.empty() ? "leave-one-out" : "train/test";
  std::vector<std::string> all_truth, all_smoothed, all_raw;
  learn::RecognitionOptions ro;
  ro.radius_factor = o.radius_factor;
  auto run = [&](const learn::MotionGraph& g, const learn::LabelledMotion& clip) {
    if (o.progress) o.progress("recognising " + clip.name);
    const learn::Recognition rec = learn::RecognizeMotion(g, clip.motion, ro);
    auto truth = Truth(clip, track);
    // Frames of a class the graph never saw cannot be recognised: they are left out, and
    // counted.
    const int gt = g.FindTrack(track);
    for (auto& l : truth)
      if (!l.empty() && (gt < 0 || g.tracks()[gt].Find(l) < 0)) {
        ++r.excluded[l];
        l.clear();
      }
    const int et = rec.labels.FindTrack(track);
    std::vector<std::string> smoothed(truth.size(), learn::kUnknownLabel), raw = smoothed;
    if (et >= 0)
      for (size_t f = 0; f < truth.size(); ++f) {
        smoothed[f] = rec.labels.labels[et][f];
        raw[f] = rec.raw.labels[et][f];
      }
    ClipResult c;
    c.clip = clip.name;
    const auto classes = Classes(clip, track);
    c.classes.assign(classes.begin(), classes.end());
    const auto es = learn::EvaluateLabels(truth, smoothed, track);
    const auto er = learn::EvaluateLabels(truth, raw, track);
    c.frames = es.frames;
    c.accuracy = es.accuracy();
    c.accuracy_raw = er.accuracy();
    c.graph_vertices = g.size();
    r.clips.push_back(c);
    all_truth.insert(all_truth.end(), truth.begin(), truth.end());
    all_smoothed.insert(all_smoothed.end(), smoothed.begin(), smoothed.end());
    all_raw.insert(all_raw.end(), raw.begin(), raw.end());
    learn::WriteFrameLabels(o.out / "labels" / (clip.name + ".csv"), rec.labels);
    learn::WriteFrameLabels(o.out / "truth" / (clip.name + ".csv"), clip.labels);
  };

  if (!o.test.empty()) {
    std::vector<const learn::LabelledMotion*> all;
    for (const auto& c : train) all.push_back(&c);
    if (o.progress) o.progress("building the motion graph");
    const learn::MotionGraph g = BuildGraph(all, o);
    g.Save(o.out / "graph.umg");
    for (const auto& c : test) {
      bool testable = false;
      const int gt = g.FindTrack(track);
      for (const auto& l : Classes(c, track))
        testable = testable || (gt >= 0 && g.tracks()[gt].Find(l) >= 0);
      if (testable) {
        run(g, c);
      } else {
        for (const auto& l : Truth(c, track))
          if (!l.empty()) ++r.excluded[l];
        r.skipped.push_back(c.name);
      }
    }
  } else {
    for (size_t i = 0; i < train.size(); ++i) {
      const auto classes = Classes(train[i], track);
      if (classes.empty()) continue;
      std::set<std::string> others;
      std::vector<const learn::LabelledMotion*> rest;
      for (size_t k = 0; k < train.size(); ++k)
        if (k != i) {
          rest.push_back(&train[k]);
          for (const auto& l : Classes(train[k], track)) others.insert(l);
        }
      bool covered = true;
      for (const auto& l : classes) covered = covered && others.count(l);
      if (!covered) {
        r.skipped.push_back(train[i].name);
        continue;
      }
      run(BuildGraph(rest, o), train[i]);
    }
  }
  if (r.clips.empty())
    throw InputError(o.test.empty() ? o.train.string() : o.test.string(), "",
                     "no labelled clip to test");
  r.smoothed = learn::EvaluateLabels(all_truth, all_smoothed, track);
  r.raw = learn::EvaluateLabels(all_truth, all_raw, track);
  learn::WriteConfusionImage(r.smoothed, o.out / "confusion.png");
  learn::WriteConfusionImage(r.raw, o.out / "confusion_raw.png");

  std::ostringstream md;
  md << "# Activity recognition (" << r.mode << ")\n\n"
     << "train: " << o.train.string() << (o.test.empty() ? "" : ", test: " + o.test.string())
     << "\n\n";
  char line[256];
  std::snprintf(line, sizeof line,
                "frame accuracy over %d labelled frames: **%.1f %%** with HMM smoothing, %.1f %% "
                "nearest neighbour (the thesis's rule)\n\n",
                r.smoothed.frames, 100 * r.smoothed.accuracy(), 100 * r.raw.accuracy());
  md << line
     << "| clip | classes | labelled frames | accuracy | accuracy (raw) |\n|---|---|---|---|---|\n";
  for (const auto& c : r.clips) {
    std::string classes;
    for (const auto& l : c.classes) classes += (classes.empty() ? "" : ", ") + l;
    std::snprintf(line, sizeof line, "| %s | %s | %d | %.1f %% | %.1f %% |\n", c.clip.c_str(),
                  classes.c_str(), c.frames, 100 * c.accuracy, 100 * c.accuracy_raw);
    md << line;
  }
  for (const auto& [label, frames] : r.excluded) {
    std::snprintf(line, sizeof line,
                  "\n%d test frames of class %s left out: no training clip has it\n", frames,
                  label.c_str());
    md << line;
  }
  if (!r.skipped.empty()) {
    md << "\nnot testable (a class no other clip has):";
    for (const auto& s : r.skipped) md << " " << s;
    md << "\n";
  }
  md << "\n## With HMM smoothing\n\n"
     << learn::ScoreTable(r.smoothed) << "\n"
     << learn::ConfusionTable(r.smoothed) << "\n## Nearest neighbour\n\n"
     << learn::ScoreTable(r.raw) << "\n"
     << learn::ConfusionTable(r.raw);
  WriteFileAtomically(o.out / "results.md", md.str());
  WriteFileAtomically(o.out / "results.json", ToJson(r).dump(1) + "\n");
  return r;
}

nlohmann::json ToJson(const ActivitiesResult& r) {
  nlohmann::json j;
  j["mode"] = r.mode;
  j["accuracy"] = r.smoothed.accuracy();
  j["accuracy_raw"] = r.raw.accuracy();
  j["frames"] = r.smoothed.frames;
  j["classes"] = learn::ToJson(r.smoothed)["classes"];
  j["confusion"] = {{"rows", r.smoothed.rows},
                    {"columns", r.smoothed.columns},
                    {"counts", learn::ToJson(r.smoothed)["confusion"]}};
  j["raw"] = learn::ToJson(r.raw);
  j["clips"] = nlohmann::json::array();
  for (const auto& c : r.clips)
    j["clips"].push_back({{"clip", c.clip},
                          {"classes", c.classes},
                          {"frames", c.frames},
                          {"accuracy", c.accuracy},
                          {"accuracy_raw", c.accuracy_raw},
                          {"graph_vertices", c.graph_vertices}});
  j["skipped"] = r.skipped;
  j["excluded_frames"] = r.excluded;
  return j;
}

}  // namespace umbra::experiment
