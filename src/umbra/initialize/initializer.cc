#include "umbra/initialize/initializer.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"
#include "umbra/body/pose_builder.h"
#include "umbra/body/shape_space.h"
#include "umbra/estimate/estimator.h"
#include "umbra/estimate/local_search.h"
#include "umbra/estimate/strategy.h"
#include "umbra/image/foreground_index.h"
#include "umbra/initialize/key_poses.h"
#include "umbra/io/motion_file.h"
#include "umbra/math/random.h"
#include "umbra/math/rotation.h"
#include "umbra/observe/foreground.h"
#include "umbra/observe/silhouette_error.h"
#include "umbra/render/silhouette.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::initialize {
namespace {

namespace fs = std::filesystem;
using body::ParameterSet;
using Clock = std::chrono::steady_clock;

const ParameterSet& Set() { return ParameterSet::Tracking(); }

double WrapAngle(double a) { return std::remainder(a, 2 * math::kPi); }

// ---- shape -------------------------------------------------------------------------------------

// The first m coefficients of a shape space in units of their standard deviations (z_i =
// varphi_i / sqrt(lambda_i), Eq. 3.20), with the stature as a linear function of them: the
// stature's gradient gives the most probable shape of a given stature under the Gaussian of the
// PCA (E[z | stature] = g (s - s0) / |g|^2).
struct ShapeModel {
  std::string sex;
  const body::ShapeSpace* space = nullptr;
  int m = 0;
  double s0 = 0;
  Eigen::VectorXd g;

  body::Shape Shape(const Eigen::VectorXd& z) const {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(space->num_components());
    for (int i = 0; i < m; ++i) c[i] = z[i] * std::sqrt(space->eigenvalues()[i]);
    return space->Reconstruct(c);
  }
  Eigen::VectorXd ForStature(double stature) const {
    return g * ((stature - s0) / std::max(g.squaredNorm(), 1e-9));
  }
};

double Stature(const body::Shape& shape) { return body::NullPoseStature(body::BodyModel(shape)); }

ShapeModel MakeShapeModel(const std::string& sex, const body::ShapeSpace& space, int m) {
  ShapeModel s;
  s.sex = sex;
  s.space = &space;
  s.m = std::min(m, space.num_components());
  s.s0 = Stature(space.MeanShape());
  s.g.resize(s.m);
  for (int i = 0; i < s.m; ++i) {
    Eigen::VectorXd z = Eigen::VectorXd::Zero(s.m);
    z[i] = 1;
    const double up = Stature(s.Shape(z));
    z[i] = -1;
    s.g[i] = (up - Stature(s.Shape(z))) / 2;
  }
  return s;
}

// The silhouettes of several frames, scored for any shape and poses (Eq. 4.26 summed over
// frames and cameras). Unlike SilhouetteError it keeps the foreground indices when the shape
// changes.
class MultiFrameFit {
 public:
  MultiFrameFit(const camera::Rig& rig, const std::vector<std::vector<image::Mask>>& masks,
                float detail_px)
      : rig_(&rig), detail_px_(detail_px) {
    for (const auto& frame : masks) {
      auto& row = index_.emplace_back();
      for (const image::Mask& m : frame) {
        row.emplace_back(m);
        foreground_ += static_cast<double>(m.Count());
      }
    }
  }
  double foreground() const { return foreground_; }
  int frames() const { return static_cast<int>(index_.size()); }

  double Error(const body::Shape& shape, const std::vector<Eigen::VectorXd>& poses) const {
    const body::BodyModel model(shape);
    const render::SilhouetteRenderer renderer(model.surface(), detail_px_);
    body::PoseState state(model);
    render::RenderScratch scratch;
    image::RowSpans spans;
    std::int64_t error = 0;
    for (size_t f = 0; f < index_.size(); ++f) {
      state.Update(Set().ToAngles(poses[f]));
      const auto& vertices = state.WorldVertices();
      for (size_t c = 0; c < rig_->size(); ++c) {
        renderer.Render((*rig_)[c], vertices, body::PartMask().set(), scratch, &spans);
        error += image::XorCountUnblocked(spans, index_[f][c]);
      }
    }
    return static_cast<double>(error);
  }

 private:
  const camera::Rig* rig_;
  float detail_px_;
  std::vector<std::vector<image::ForegroundIndex>> index_;
  double foreground_ = 0;
};

// A compass search over a real vector (the shape coefficients and the frames' pelvis heights):
// each sweep tries +step and -step per coordinate and keeps a move that lowers f; a sweep
// without a move halves the steps. The pose's CompassSearch (local_search.h) works on the
// parameter sets only.
struct VectorSearch {
  Eigen::VectorXd x;
  double value = 0;
  int evaluations = 0;
};
VectorSearch MinimiseByCompass(const std::function<double(const Eigen::VectorXd&)>& f,
                               const Eigen::VectorXd& start, Eigen::VectorXd step,
                               const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                               int max_evaluations, double min_step_fraction) {
  VectorSearch r;
  r.x = start.cwiseMax(lo).cwiseMin(hi);
  r.value = f(r.x);
  r.evaluations = 1;
  const Eigen::VectorXd min_step = min_step_fraction * step;
  while (r.evaluations < max_evaluations) {
    bool moved = false, searching = false;
    for (int k = 0; k < r.x.size() && r.evaluations < max_evaluations; ++k) {
      if (!(step[k] > min_step[k])) continue;
      searching = true;
      for (const double sign : {1.0, -1.0}) {
        if (r.evaluations >= max_evaluations) break;
        Eigen::VectorXd trial = r.x;
        trial[k] = std::clamp(trial[k] + sign * step[k], lo[k], hi[k]);
        if (trial[k] == r.x[k]) continue;
        const double v = f(trial);
        ++r.evaluations;
        if (v < r.value) {
          r.value = v;
          r.x = trial;
          moved = true;
          break;
        }
      }
    }
    if (!searching) break;
    if (!moved) step *= 0.5;
  }
  return r;
}

// ---- pose --------------------------------------------------------------------------------------

// The silhouette error plus a pull of the parameters the silhouettes show poorly towards the
// nearest of the key poses: per limb, the squared distance of its parameters to the closest key
// pose's, weighted (a Gaussian mixture over the library, in effect). Without it an
// initialisation of realistic silhouettes folds or crosses arms the segmentation shows thin (a
// T-pose seen from the front: the stretched arms a few pixels high), or leaves forearms twisted
// to their limits, and scores lower than the truth doing so. A limb whose parts the partial
// model leaves out is left out too (4.4.2).
class PosePrior : public Evaluator {
 public:
  struct Group {
    std::vector<int> params;
    std::vector<double> weights;         // pixels per squared unit
    std::vector<Eigen::VectorXd> means;  // per key pose, the group's values
    body::PartMask parts;                // parts its parameters move
  };
  PosePrior(const Evaluator& base, std::vector<Group> groups)
      : base_(&base), groups_(std::move(groups)) {}
  std::unique_ptr<Scratch> NewScratch() const override { return base_->NewScratch(); }
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& scratch) const override {
    return base_->Error(pose, parts, scratch) + Prior(pose, parts);
  }
  double Prior(const Eigen::VectorXd& pose, const body::PartMask& parts) const {
    double prior = 0;
    for (const Group& g : groups_) {
      if ((g.parts & parts).none()) continue;
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::VectorXd& m : g.means) {
        double d = 0;
        for (size_t i = 0; i < g.params.size(); ++i)
          d += g.weights[i] * (pose[g.params[i]] - m[i]) * (pose[g.params[i]] - m[i]);
        best = std::min(best, d);
      }
      prior += best;
    }
    return prior;
  }

 private:
  const Evaluator* base_;
  std::vector<Group> groups_;
};

// The limbs of the prior and their weights in pixels per squared radian, in proportion to the
// foreground's size so that they weigh alike at any resolution and distance: at a foreground
// of 15,000 pixels (three cameras of 384x288 at 4 m), 90 degrees of torsion or of a shoulder
// blade cost about 450 pixels, an elbow folded 140 degrees more than the nearest key pose's
// about 550, an upper arm 90 degrees from every key pose's about 370.
std::vector<PosePrior::Group> PriorGroups(double foreground_px) {
  const double torsion = 0.012 * foreground_px, elbow = 0.006 * foreground_px,
               shoulder = 0.01 * foreground_px;
  const std::vector<std::pair<std::vector<const char*>, std::vector<double>>> limbs = {
      {{"SBL.rn", "SBL.rb", "OAL.rt", "OAL.rn", "OAL.rb", "UAL.rt", "UAL.rn"},
       {torsion, torsion, torsion, shoulder, shoulder, torsion, elbow}},
      {{"SBR.rn", "SBR.rb", "OAR.rt", "OAR.rn", "OAR.rb", "UAR.rt", "UAR.rn"},
       {torsion, torsion, torsion, shoulder, shoulder, torsion, elbow}},
      {{"OSL.rt", "USL.rt"}, {torsion, torsion}},
      {{"OSR.rt", "USR.rt"}, {torsion, torsion}},
  };
  std::vector<PosePrior::Group> groups;
  for (const auto& [names, weights] : limbs) {
    PosePrior::Group g;
    for (const char* n : names) {
      g.params.push_back(body::TrackingParam(n));
      for (const int part : Set().MovedParts(g.params.back())) g.parts.set(part);
    }
    g.weights = weights;
    for (const KeyPose& k : KeyPoses()) {
      Eigen::VectorXd m(g.params.size());
      for (size_t i = 0; i < g.params.size(); ++i) m[i] = k.pose[g.params[i]];
      g.means.push_back(m);
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

double FullError(const Evaluator& e, const Eigen::VectorXd& pose) {
  return e.Error(pose, body::PartMask().set(), *e.NewScratch());
}

struct Candidate {
  int key = 0;
  double heading = 0;
  Eigen::VectorXd pose;
  double error = 0;
};

// Mean floor position of the surface vertices above 30 % of the body's height: where the
// footprint's upper centre lies for this pose.
Eigen::Vector2d UpperCentre(const body::BodyModel& model, const Eigen::VectorXd& pose,
                            double floor_z) {
  body::PoseState state(model);
  state.Update(Set().ToAngles(pose));
  const auto& v = state.WorldVertices();
  float top = -std::numeric_limits<float>::infinity();
  for (const auto& p : v) top = std::max(top, p.z());
  const double from = floor_z + 0.3 * (top - floor_z);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& p : v)
    if (p.z() >= from) {
      sum += Eigen::Vector2d(p.x(), p.y());
      ++n;
    }
  return n > 0 ? Eigen::Vector2d(sum / n)
               : Eigen::Vector2d(pose[body::TrackingParam("BEC.x")],
                                 pose[body::TrackingParam("BEC.y")]);
}

// Height of the top of the model in `pose` above its lowest vertex.
double PoseHeight(const body::BodyModel& model, const Eigen::VectorXd& pose) {
  body::PoseState state(model);
  state.Update(Set().ToAngles(pose));
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (const auto& p : state.WorldVertices()) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  return hi - lo;
}

// BIHS with its spreads widened to `cap_deg` per frame (and the pelvis to `translation_mm`): a
// start far from the truth needs more than one frame of motion to reach it. No retry: there is
// no error history to compare with.
std::unique_ptr<estimate::Estimator> WideBihs(double cap_deg, double translation_mm, int budget) {
  estimate::StrategyConfig config = estimate::BuiltinStrategy("bihs");
  config.sampler.cap_deg = cap_deg;
  config.sampler.translation_cap_mm = translation_mm;
  config.retry.error_ratio = 0;
  estimate::EstimatorOptions options;
  options.budget = budget;
  // A low frame rate lets every sigma (vmax / fps, 3.3.2) reach the cap.
  return estimate::MakeEstimator(config, Set(), 1.0, options);
}

struct Refined {
  Eigen::VectorXd pose;
  double error = 0;  // with the prior
  std::int64_t evaluations = 0;
};

// Samples from `start` with wide spreads (30 degrees, 150 mm per step), then with the
// table's at most 12.5 degrees, each BIHS with its polish and limb restarts, all on one frame.
Refined RefinePose(const Evaluator& evaluator, const Eigen::VectorXd& start, std::uint64_t seed,
                   int budget) {
  Refined r;
  auto wide = WideBihs(30.0, 150.0, budget);
  wide->Initialize(start);
  const auto first = wide->Step(evaluator, 0, seed);
  auto narrow = WideBihs(12.5, 60.0, budget);
  narrow->SetParticles(wide->particles());
  const auto second = narrow->Step(evaluator, 1, seed);
  r.evaluations = first.evaluations + second.evaluations + 1;
  r.pose = second.estimate;
  r.error = second.estimate_error >= 0 ? second.estimate_error : second.best_error;
  // The estimate is the particles' weighted mean, polished: it can end above a good start.
  const double start_error = FullError(evaluator, start);
  if (start_error < r.error) {
    r.pose = start;
    r.error = start_error;
  }
  return r;
}

std::vector<CameraFit> FitPerCamera(const observe::SilhouetteError& evaluator,
                                    const std::vector<image::Mask>& masks,
                                    const Eigen::VectorXd& pose) {
  std::vector<CameraFit> fits;
  for (size_t c = 0; c < masks.size(); ++c) {
    const image::ForegroundIndex index(masks[c]);
    const image::ShapeCounts n =
        image::CountShapeUnblocked(evaluator.Render(pose, static_cast<int>(c)), index);
    CameraFit fit;
    fit.camera = evaluator.rig()[c].name();
    fit.foreground_px = n.f;
    fit.model_px = n.p;
    fit.error_px = n.Xor();
    const std::int64_t uni = n.p + n.f - n.pf;
    fit.iou = uni > 0 ? static_cast<double>(n.pf) / static_cast<double>(uni) : 0.0;
    fits.push_back(fit);
  }
  return fits;
}

double TotalForeground(const std::vector<image::Mask>& masks) {
  double n = 0;
  for (const image::Mask& m : masks) n += static_cast<double>(m.Count());
  return n;
}

// One frame of the capture as the initialisation sees it.
struct Frame {
  int number = 0;
  std::vector<image::Mask> masks;
  Footprint footprint;
  std::vector<PosePrior::Group> prior;
};

// A pose hypothesis followed over the shape frames.
struct Hypothesis {
  int key = 0;
  std::vector<Eigen::VectorXd> poses;  // per frame
  std::vector<double> errors;          // per frame, with the prior
  double total = 0;
};

}  // namespace

// ---- Initialize
// ----------------------------------------------------------------------------------

InitResult Initialize(const io::Capture& capture, const InitOptions& options) {
  const auto t0 = Clock::now();
  const std::string toml = capture.Resolve("capture.toml").string();
  auto stage = [&](const char* name) {
    if (options.progress) options.progress(name);
  };
  // --- Everything that can be refused before any work.
  io::ValidateOptions validate;
  validate.cameras = options.cameras;
  validate.cameras_source = options.cameras_source;
  validate.require_initial_pose = false;
  io::ValidateCapture(capture, validate);
  std::vector<std::string> names = options.cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  std::vector<int> camera_index;
  for (const auto& n : names) camera_index.push_back(capture.FindCamera(n));
  const camera::Rig rig = capture.rig.Subset(names, options.cameras_source);
  const int first = capture.first_frame, end = capture.first_frame + capture.frame_count;
  const int frame0 = options.frame < 0 ? first : options.frame;
  if (frame0 < first || frame0 >= end)
    throw InputError(
        "--start", std::to_string(frame0),
        "outside the capture's frames " + std::to_string(first) + ".." + std::to_string(end - 1));
  if (options.shape_frames < 1 || options.shape_frames > end - frame0)
    throw InputError("--frames", std::to_string(options.shape_frames),
                     "expected 1.." + std::to_string(end - frame0) +
                         " (frames of the capture from frame " + std::to_string(frame0) + ")");
  if (options.sex != "auto" && options.sex != "male" && options.sex != "female")
    throw InputError("--sex", options.sex, "expected auto, male or female");
  if (options.pose && options.pose->size() != Set().size())
    throw InputError(
        toml, "subjects.initial_pose",
        "expected a pose of the tracking set (" + std::to_string(Set().size()) + " values)");
  std::unique_ptr<tbb::global_control> threads;
  if (options.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    options.threads);
  // The frames: the first, then the shape frames spaced frame_spacing_s apart (closer when the
  // capture is short), and one half a second on for the direction of travel.
  const int last = end - 1;
  int spacing = std::max(1, static_cast<int>(std::lround(options.frame_spacing_s * capture.fps)));
  if (options.shape_frames > 1)
    spacing = std::min(spacing, (last - frame0) / (options.shape_frames - 1));
  std::vector<int> shape_frames;
  for (int i = 0; i < options.shape_frames; ++i) shape_frames.push_back(frame0 + i * spacing);
  const int travel_frame =
      std::min(last, frame0 + std::max(1, static_cast<int>(std::lround(0.5 * capture.fps))));

  stage("segmenting");
  observe::ForegroundSource source(capture, camera_index, options.segmentation);
  std::map<int, std::vector<image::Mask>> masks;
  std::set<int> needed(shape_frames.begin(), shape_frames.end());
  needed.insert(travel_frame);
  for (const int f : needed) masks[f] = source.Read(f);  // in frame order (videos read forwards)
  if (std::all_of(masks.at(frame0).begin(), masks.at(frame0).end(),
                  [](const image::Mask& m) { return m.None(); }))
    throw InputError(toml, "frame " + std::to_string(frame0),
                     "no foreground in any camera: nobody to initialise (is the person in view, "
                     "the background clip of the empty scene?)");

  stage("footprint");
  HullOptions hull;
  hull.floor_z = capture.scene.floor_z;
  std::vector<Frame> frames;
  for (const int f : shape_frames) {
    Frame& fr = frames.emplace_back();
    fr.number = f;
    fr.masks = masks.at(f);
    fr.footprint = FindFootprint(rig, fr.masks, hull);
    fr.prior = PriorGroups(TotalForeground(fr.masks));
  }
  InitResult result;
  result.frame = frame0;
  result.footprint = frames[0].footprint;
  const Footprint& fp = result.footprint;
  if (!fp.found)
    throw InputError(toml, "frame " + std::to_string(frame0),
                     "no two cameras see a person-sized blob in common (the visual hull of the "
                     "foreground is empty): check the calibrations and that the person is in view "
                     "of at least two cameras");
  // Where the person goes in the first half second: a walker faces that way.
  Eigen::Vector2d travel = Eigen::Vector2d::Zero();
  if (travel_frame != frame0) {
    const Footprint later = FindFootprint(rig, masks.at(travel_frame), hull);
    if (later.found) travel = later.upper_centre - fp.upper_centre;
  }
  const double travel_s = (travel_frame - frame0) / capture.fps;
  const bool travelling = travel_s > 0 && travel.norm() / travel_s > 400.0;  // mm/s
  const double travel_heading = std::atan2(travel.y(), travel.x());

  // --- Shape spaces: the screening uses one sex; the fit tries both unless told.
  const body::ShapeSpace male_space = body::ShapeSpace::Builtin("male");
  const body::ShapeSpace female_space = body::ShapeSpace::Builtin("female");
  std::vector<ShapeModel> sexes;
  if (!options.shape) {
    if (options.sex != "female")
      sexes.push_back(MakeShapeModel("male", male_space, options.shape_components));
    if (options.sex != "male")
      sexes.push_back(MakeShapeModel("female", female_space, options.shape_components));
  }
  std::int64_t evaluations = 0;
  const Eigen::VectorXd sigma = Set().InterFrameSigma(25.0);

  // --- Candidates: key poses x headings, each drawn in the most probable shape of the stature
  // its height implies, its root searched locally.
  stage("candidates");
  const std::vector<KeyPose>& keys = KeyPoses();
  std::vector<body::Shape> key_shapes;
  if (options.shape) {
    key_shapes.assign(keys.size(), *options.shape);
  } else {
    const ShapeModel& screen = sexes.front();
    const body::BodyModel mean_model(screen.Shape(Eigen::VectorXd::Zero(screen.m)));
    for (const KeyPose& k : keys) {
      const double ratio = PoseHeight(mean_model, k.pose) / screen.s0;
      const double hull_height = fp.top_z - hull.floor_z - 0.5 * hull.fine_mm;
      const double stature = std::clamp(hull_height / ratio, 1450.0, 2050.0);
      key_shapes.push_back(screen.Shape(screen.ForStature(stature)));
    }
  }
  std::vector<std::unique_ptr<body::BodyModel>> key_models;
  std::vector<std::unique_ptr<observe::SilhouetteError>> key_silhouettes;
  std::vector<std::unique_ptr<PosePrior>> key_evaluators;
  for (size_t k = 0; k < keys.size(); ++k) {
    key_models.push_back(std::make_unique<body::BodyModel>(key_shapes[k]));
    key_silhouettes.push_back(std::make_unique<observe::SilhouetteError>(*key_models.back(), Set(),
                                                                         rig, options.detail_px));
    key_silhouettes.back()->SetFrame(frames[0].masks);
    key_evaluators.push_back(std::make_unique<PosePrior>(*key_silhouettes.back(), frames[0].prior));
  }
  std::vector<double> headings;
  for (int i = 0; i < 12; ++i) headings.push_back(WrapAngle(i * math::kPi / 6));
  const double axis = std::atan2(fp.major_axis.y(), fp.major_axis.x());
  for (const double a : {axis, axis + math::kPi / 2, axis + math::kPi, axis - math::kPi / 2})
    headings.push_back(WrapAngle(a));
  if (travelling) headings.push_back(travel_heading);

  std::vector<Candidate> candidates;
  if (!options.pose)
    for (size_t k = 0; k < keys.size(); ++k)
      for (const double h : headings) candidates.push_back({static_cast<int>(k), h, {}, 0});
  Eigen::VectorXd root_step = Eigen::VectorXd::Zero(Set().size());
  root_step[body::TrackingParam("BEC.x")] = 100;
  root_step[body::TrackingParam("BEC.y")] = 100;
  root_step[body::TrackingParam("BEC.z")] = 50;
  root_step[body::TrackingParam("BEC.rt")] = math::DegToRad(12);
  std::vector<int> spent(candidates.size(), 0);
  tbb::parallel_for(size_t{0}, candidates.size(), [&](size_t i) {
    Candidate& c = candidates[i];
    const body::BodyModel& model = *key_models[c.key];
    Eigen::VectorXd pose =
        PlaceKeyPose(model, keys[c.key].pose, c.heading, fp.upper_centre, hull.floor_z);
    const Eigen::Vector2d shift = fp.upper_centre - UpperCentre(model, pose, hull.floor_z);
    pose[body::TrackingParam("BEC.x")] += shift.x();
    pose[body::TrackingParam("BEC.y")] += shift.y();
    estimate::CompassSearchOptions o;
    o.max_evaluations = 48;
    o.min_step_fraction = 1.0 / 8;
    const auto found = estimate::CompassSearch(*key_evaluators[c.key], Set(), pose, root_step, o);
    c.pose = found.pose;
    c.error = found.error;
    spent[i] = found.evaluations;
  });
  // The best distinct ones (another key pose, or a heading 45 degrees away) get a local search
  // of every parameter.
  auto distinct_best = [&](int count, const std::vector<size_t>& order) {
    std::vector<size_t> picked;
    for (const size_t i : order) {
      if (static_cast<int>(picked.size()) >= count) break;
      bool distinct = true;
      for (const size_t j : picked)
        if (candidates[i].key == candidates[j].key &&
            std::abs(WrapAngle(candidates[i].pose[body::TrackingParam("BEC.rt")] -
                               candidates[j].pose[body::TrackingParam("BEC.rt")])) <
                math::DegToRad(45))
          distinct = false;
      if (distinct) picked.push_back(i);
    }
    return picked;
  };
  auto by_error = [&] {
    std::vector<size_t> order(candidates.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return candidates[a].error < candidates[b].error; });
    return order;
  };
  std::vector<size_t> local = distinct_best(12, by_error());
  if (travelling) {
    // The best candidate facing the direction of travel is always among them.
    for (const size_t i : by_error())
      if (std::abs(WrapAngle(candidates[i].pose[body::TrackingParam("BEC.rt")] - travel_heading)) <
          math::DegToRad(30)) {
        if (std::find(local.begin(), local.end(), i) == local.end()) local.push_back(i);
        break;
      }
  }
  Eigen::VectorXd all_step = 0.5 * sigma;
  all_step[body::TrackingParam("BEC.x")] = all_step[body::TrackingParam("BEC.y")] = 60;
  all_step[body::TrackingParam("BEC.z")] = 30;
  all_step[body::TrackingParam("BEC.rt")] = math::DegToRad(8);
  spent.resize(candidates.size() + local.size(), 0);
  tbb::parallel_for(size_t{0}, local.size(), [&](size_t n) {
    Candidate& c = candidates[local[n]];
    estimate::CompassSearchOptions o;
    o.max_evaluations = 300;
    const auto found = estimate::CompassSearch(*key_evaluators[c.key], Set(), c.pose, all_step, o);
    c.pose = found.pose;
    c.error = found.error;
    spent[candidates.size() + n] = found.evaluations;
  });
  for (const int n : spent) evaluations += n;

  // --- Refinement of the best few by sampling, on the first frame.
  stage("refining");
  std::vector<size_t> order = local;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return candidates[a].error < candidates[b].error; });
  std::vector<size_t> picked = distinct_best(3, order);
  if (travelling)
    for (const size_t i : order)
      if (std::abs(WrapAngle(candidates[i].pose[body::TrackingParam("BEC.rt")] - travel_heading)) <
          math::DegToRad(30)) {
        if (std::find(picked.begin(), picked.end(), i) == picked.end()) picked.push_back(i);
        break;
      }
  std::vector<Hypothesis> hypotheses;
  if (options.pose) {
    Hypothesis& h = hypotheses.emplace_back();
    h.key = 0;
    h.poses = {*options.pose};
    Set().Clamp(h.poses[0]);
    h.errors = {FullError(*key_evaluators[0], h.poses[0])};
    result.key_pose = "given";
  }
  for (size_t n = 0; n < picked.size(); ++n) {
    const Candidate& c = candidates[picked[n]];
    const Refined r = RefinePose(*key_evaluators[c.key], c.pose,
                                 math::HashKey({options.seed, 0x696E6974ULL, n}), 4000);
    evaluations += r.evaluations;
    Hypothesis& h = hypotheses.emplace_back();
    h.key = c.key;
    h.poses = {r.pose};
    h.errors = {r.error};
  }
  std::stable_sort(
      hypotheses.begin(), hypotheses.end(),
      [](const Hypothesis& a, const Hypothesis& b) { return a.errors[0] < b.errors[0]; });

  // --- The later frames: each hypothesis that fits the first frame about as well as the best is
  // followed there (moved with the footprint, then sampled), and the lowest error over all
  // frames wins. A wrong heading that explains one frame's silhouettes does not explain them all
  // once the person moves.
  stage("frames");
  const double best_first = hypotheses.front().errors[0];
  std::vector<Hypothesis> followed;
  for (const Hypothesis& h : hypotheses)
    if (followed.empty() || (!options.pose && h.errors[0] <= 1.15 * best_first))
      followed.push_back(h);
  for (size_t n = 0; n < followed.size(); ++n) {
    Hypothesis& h = followed[n];
    for (size_t f = 1; f < frames.size(); ++f) {
      Eigen::VectorXd start = h.poses[f - 1];
      const Footprint& now = frames[f].footprint;
      const Footprint& before = frames[f - 1].footprint;
      if (now.found && before.found) {
        start[body::TrackingParam("BEC.x")] += now.upper_centre.x() - before.upper_centre.x();
        start[body::TrackingParam("BEC.y")] += now.upper_centre.y() - before.upper_centre.y();
      }
      observe::SilhouetteError silhouette(*key_models[h.key], Set(), rig, options.detail_px);
      silhouette.SetFrame(frames[f].masks);
      const PosePrior evaluator(silhouette, frames[f].prior);
      const Refined r =
          RefinePose(evaluator, start, math::HashKey({options.seed, 0x6672616D65ULL, n, f}), 2500);
      evaluations += r.evaluations;
      h.poses.push_back(r.pose);
      h.errors.push_back(r.error);
    }
    h.total = std::accumulate(h.errors.begin(), h.errors.end(), 0.0);
  }
  const Hypothesis chosen =
      *std::min_element(followed.begin(), followed.end(),
                        [](const Hypothesis& a, const Hypothesis& b) { return a.total < b.total; });
  if (!options.pose) result.key_pose = keys[chosen.key].name;
  std::vector<Eigen::VectorXd> poses = chosen.poses;
  // The shape the poses were found with (the given one, or the stature-matched one of the key
  // pose).
  body::Shape shape = options.shape ? *options.shape : key_shapes[chosen.key];

  // --- Shape: PCA coefficients and the frames' pelvis heights by compass search, alternating
  // with the frames' poses, for each sex.
  if (!options.shape) {
    stage("shape");
    std::vector<std::vector<image::Mask>> frame_masks;
    for (const Frame& f : frames) frame_masks.push_back(f.masks);
    const MultiFrameFit fit(rig, frame_masks, options.detail_px);
    const double prior_weight = 0.002 * fit.foreground();  // pixels per squared z
    const int n = fit.frames();
    double best = std::numeric_limits<double>::infinity();
    for (const ShapeModel& sm : sexes) {
      Eigen::VectorXd z = sm.ForStature(Stature(shape));
      std::vector<Eigen::VectorXd> p = poses;
      double value = 0;
      for (int round = 0; round < 3; ++round) {
        // x = (z_1..z_m, pelvis height offset per frame).
        Eigen::VectorXd x(sm.m + n), step(sm.m + n), lo(sm.m + n), hi(sm.m + n);
        x << z, Eigen::VectorXd::Zero(n);
        step << Eigen::VectorXd::Constant(sm.m, round == 0 ? 0.5 : 0.25),
            Eigen::VectorXd::Constant(n, 20.0);
        lo << Eigen::VectorXd::Constant(sm.m, -kShapeBoundSd), Eigen::VectorXd::Constant(n, -150.0);
        hi << Eigen::VectorXd::Constant(sm.m, kShapeBoundSd), Eigen::VectorXd::Constant(n, 150.0);
        auto objective = [&](const Eigen::VectorXd& v) {
          std::vector<Eigen::VectorXd> moved = p;
          for (int f = 0; f < n; ++f) moved[f][body::TrackingParam("BEC.z")] += v[sm.m + f];
          return fit.Error(sm.Shape(v.head(sm.m)), moved) +
                 prior_weight * v.head(sm.m).squaredNorm();
        };
        const VectorSearch s = MinimiseByCompass(objective, x, step, lo, hi, 160, 1.0 / 8);
        evaluations += static_cast<std::int64_t>(s.evaluations) * n;
        z = s.x.head(sm.m);
        for (int f = 0; f < n; ++f) p[f][body::TrackingParam("BEC.z")] += s.x[sm.m + f];
        // The poses with the new shape.
        const body::BodyModel model(sm.Shape(z));
        std::vector<estimate::CompassSearchResult> polished(n);
        tbb::parallel_for(0, n, [&](int f) {
          observe::SilhouetteError silhouette(model, Set(), rig, options.detail_px);
          silhouette.SetFrame(frame_masks[f]);
          const PosePrior evaluator(silhouette, frames[f].prior);
          estimate::CompassSearchOptions o;
          o.max_evaluations = 600;
          polished[f] = estimate::CompassSearch(evaluator, Set(), p[f], 0.5 * sigma, o);
        });
        value = prior_weight * z.squaredNorm();
        for (int f = 0; f < n; ++f) {
          p[f] = polished[f].pose;
          value += polished[f].error;
          evaluations += polished[f].evaluations;
        }
      }
      if (value < best) {
        best = value;
        result.sex = sm.sex;
        result.coefficients = z;
        shape = sm.Shape(z);
        poses = p;
      }
    }
  } else {
    result.sex = "given";
  }

  // --- The first pose once more with the final shape: the default BIHS with its polish and
  // restarts, from the pose so far; the lower error of the two wins.
  stage("final");
  const body::BodyModel model(shape);
  observe::SilhouetteError silhouette(model, Set(), rig, options.detail_px);
  silhouette.SetFrame(frames[0].masks);
  const PosePrior evaluator(silhouette, frames[0].prior);
  Eigen::VectorXd pose = poses[0];
  if (!options.pose) {
    const double before = FullError(evaluator, pose);
    // With ten times the samples of BIHS's limb restarts: an arm raised and bent, far from every
    // key pose, is found only by a global search of the limb (local_search.h, RestartSearch).
    estimate::StrategyConfig config = estimate::BuiltinStrategy("bihs");
    config.restart.samples *= 10;
    config.restart.keep = 6;
    config.restart.evaluations = 300;
    config.retry.error_ratio = 0;
    estimate::EstimatorOptions o;
    o.budget = 10000;
    auto bihs = estimate::MakeEstimator(config, Set(), capture.fps, o);
    bihs->Initialize(pose);
    const auto r = bihs->Step(evaluator, frame0, math::HashKey({options.seed, 0x66696E616CULL}));
    evaluations += r.evaluations + 1;
    const double after = r.estimate_error >= 0 ? r.estimate_error : r.best_error;
    if (after < before) pose = r.estimate;
  } else {
    pose = *options.pose;  // a given pose is kept; only its fit is reported
  }

  result.pose = pose;
  result.shape = shape;
  result.stature_mm = Stature(shape);
  result.shape_at_bound = !options.shape && result.coefficients.size() > 0 &&
                          result.coefficients.cwiseAbs().maxCoeff() >= kShapeBoundSd - 1e-9;
  result.scale_warning = result.stature_mm < kMinPlausibleStatureMm ||
                         result.stature_mm > kMaxPlausibleStatureMm || result.shape_at_bound;
  result.heading_deg = math::RadToDeg(WrapAngle(pose[body::TrackingParam("BEC.rt")]));
  result.cameras = FitPerCamera(silhouette, frames[0].masks, pose);
  double iou = 0;
  for (const CameraFit& c : result.cameras) {
    result.error_px += static_cast<double>(c.error_px);
    result.foreground_px += static_cast<double>(c.foreground_px);
    iou += c.iou;
  }
  result.mean_iou = result.cameras.empty() ? 0 : iou / static_cast<double>(result.cameras.size());
  result.shape_frames = options.shape ? std::vector<int>{} : shape_frames;
  result.evaluations = evaluations;
  result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return result;
}

// ---- capture.toml
// --------------------------------------------------------------------------------

bool HasInitialPose(const io::Capture& capture) {
  return !capture.subjects.empty() && !capture.subjects[0].initial_set.empty();
}

bool HasShape(const io::Capture& capture) {
  return !capture.subjects.empty() && capture.subjects[0].shape.has_value();
}

WriteReport WriteInitialization(const io::Capture& capture, const InitResult& result, bool force) {
  io::Capture c = capture;
  if (c.subjects.empty()) c.subjects.emplace_back();
  io::CaptureSubject& s = c.subjects[0];
  WriteReport report;
  if (HasInitialPose(capture) && !force) {
    report.kept_pose = true;
  } else {
    s.initial_set = std::string(Set().name());
    s.initial_values = io::PoseToFileUnits(Set(), result.pose);
    report.wrote_pose = true;
  }
  if (HasShape(capture) && !force) {
    report.kept_shape = true;
    report.shape_file = s.shape_file;
  } else if (result.sex != "given") {
    // Never over a file of the recording (groundtruth/shape.json of a simulation, say).
    s.shape_file = "subject/shape.json";
    s.shape = result.shape;
    const fs::path file = capture.root / s.shape_file;
    io::WriteShapeFile(file.string() + ".tmp", result.shape);
    std::error_code ec;
    fs::rename(file.string() + ".tmp", file, ec);
    if (ec) throw InputError(file.string(), "", "cannot write the shape file: " + ec.message());
    report.wrote_shape = true;
    report.shape_file = s.shape_file;
  }
  if (report.wrote_pose || report.wrote_shape)
    WriteFileAtomically(capture.root / "capture.toml", io::CaptureToml(c, capture.root));
  return report;
}

}  // namespace umbra::initialize
