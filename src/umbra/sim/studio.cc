#include "umbra/sim/studio.h"

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "umbra/body/kinematics.h"
#include "umbra/body/shape_space.h"
#include "umbra/image/image_file.h"
#include "umbra/io/bvh.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/load_motion.h"
#include "umbra/io/retarget.h"
#include "umbra/math/rotation.h"
#include "umbra/sim/appearance.h"
#include "umbra/sim/builtin_motion.h"
#include "umbra/sim/scene.h"
#include "umbra/util/error.h"

namespace umbra::sim {
namespace fs = std::filesystem;
namespace {

using body::ParameterSet;

constexpr double kVolumeMarginMm = 100.0;
constexpr double kNoiseSigma = 2.0;  // sensor noise, grey levels
constexpr int kJpegQuality = 80;
constexpr double kShadowStrength = 0.5;  // the diffuse share of the floor's light

// ---- subject shape ----------------------------------------------------------------------------

struct ChosenShape {
  body::Shape shape;
  std::string description;
  std::string sex = "male";
};

std::mt19937_64 Rng(std::uint64_t seed, std::uint64_t stream) {
  return std::mt19937_64(MixSeeds(seed, stream));
}

ChosenShape ChooseShape(const StudioOptions& o, const std::string& subject) {
  ChosenShape c;
  c.description = subject;
  if (subject == "mean-male") {
    c.shape = body::Shape::MeanMale();
  } else if (subject == "mean-female") {
    c.shape = body::ShapeSpace::Builtin("female").MeanShape();
    c.sex = "female";
  } else if (subject == "random" || subject == "random-male" || subject == "random-female") {
    c.sex = subject == "random-male"        ? "male"
            : subject == "random-female"    ? "female"
            : (MixSeeds(o.seed, 0x5E7) & 1) ? "female"
                                            : "male";
    std::mt19937_64 rng = Rng(o.seed, 0x5A4E);
    c.shape = body::ShapeSpace::Builtin(c.sex).Sample(rng);
    c.description = subject + " (" + c.sex + ", seed " + std::to_string(o.seed) + ")";
  } else if (subject.rfind("ansur:", 0) == 0) {
    const std::string id_text = subject.substr(6);
    long long id = 0;
    try {
      std::size_t used = 0;
      id = std::stoll(id_text, &used);
      if (used != id_text.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw InputError("--subject", subject, "expected ansur:<subjectid> with a numeric id");
    }
    const fs::path dir = o.ansur_dir.empty() ? DefaultAnsurDir() : o.ansur_dir;
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
      throw InputError("--ansur", dir.string(),
                       "ANSUR II folder not found (it must hold ansur2_male.csv and "
                       "ansur2_female.csv); pass --ansur DIR");
    for (const char* sex : {"male", "female"}) {
      const fs::path csv = dir / ("ansur2_" + std::string(sex) + ".csv");
      if (!fs::exists(csv, ec)) throw InputError("--ansur", csv.string(), "missing ANSUR II file");
      const body::AnsurTable table = body::ReadAnsur(csv);
      for (std::size_t i = 0; i < table.subject_ids.size(); ++i)
        if (table.subject_ids[i] == id) {
          c.shape = body::ShapeFromAnsurRow(table.rows[i]);
          c.sex = sex;
          c.description = subject + " (" + sex + ")";
          return c;
        }
    }
    throw InputError("--subject", subject,
                     "no subject with this subjectid in " + dir.string() + "/ansur2_*.csv");
  } else if (subject != "motion") {
    throw InputError("--subject", subject,
                     "expected mean-male, mean-female, ansur:<subjectid>, random, random-male, "
                     "random-female or motion");
  }
  return c;
}

// ---- motion -----------------------------------------------------------------------------------

int Index(const ParameterSet& set, const char* name) { return set.Find(name); }

double LegLength(const body::Shape& s) {
  return s.lengths[19] + s.lengths[20] + s.lengths[24] + s.lengths[25];  // l20 + l21 + l25 + l26
}

// Replays the poses on another body: the pelvis path scales with the leg length so that feet
// slide as little as on the original body.
void SwapShape(io::Motion& m, const body::Shape& shape) {
  const double ratio = LegLength(shape) / LegLength(m.shape);
  const int ix = Index(*m.set, "BEC.x"), iy = Index(*m.set, "BEC.y"), iz = Index(*m.set, "BEC.z");
  if (!m.poses.empty() && ix >= 0) {
    const Eigen::Vector3d first(m.poses[0][ix], m.poses[0][iy], m.poses[0][iz]);
    for (Eigen::VectorXd& p : m.poses) {
      p[ix] = first.x() + ratio * (p[ix] - first.x());
      p[iy] = first.y() + ratio * (p[iy] - first.y());
      p[iz] = first.z() + ratio * (p[iz] - first.z());
    }
  }
  m.shape = shape;
}

// Shifts the motion vertically onto the floor z = 0: the lowest surface vertex of each frame is
// collected and the clip is lowered by the 25th percentile of those heights. Most frames stand
// on a foot, so that is the contact height; the minimum would be a toe that dips through the
// floor for a frame (the tracking set has rigid ankles), leaving every other frame floating.
void PutOnFloor(io::Motion& m) {
  const body::BodyModel model(m.shape);
  body::PoseState state(model);
  std::vector<double> lowest;
  for (const Eigen::VectorXd& p : m.poses) {
    state.Update(m.set->ToAngles(p));
    double low = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3f& v : state.WorldVertices()) low = std::min(low, double(v.z()));
    if (std::isfinite(low)) lowest.push_back(low);
  }
  const int iz = Index(*m.set, "BEC.z");
  if (lowest.empty() || iz < 0) return;
  const std::size_t q = lowest.size() / 4;
  std::nth_element(lowest.begin(), lowest.begin() + q, lowest.end());
  for (Eigen::VectorXd& p : m.poses) p[iz] -= lowest[q];
}

io::Motion LoadMotion(const StudioOptions& o, const std::string& subject, const ChosenShape& who) {
  const std::string& spec = o.motion;
  if (spec.rfind("builtin:", 0) == 0) {
    const std::string name = spec.substr(8);
    if (subject == "motion")
      throw InputError("--subject", "motion", "a builtin motion has no shape of its own");
    BuiltinMotionOptions b;
    b.fps = o.fps;
    b.start = o.start;
    b.frames = o.frames;
    return MakeBuiltinMotion(name, who.shape, b);
  }
  io::MotionLoadOptions load;
  load.fps = o.fps;
  load.start = o.start;
  load.frames = o.frames;
  load.expected = "a BVH file, an umbra motion file (.json) or builtin:NAME";
  if (o.progress)
    load.progress = [&](int done, int total) { o.progress("retargeting", done, total); };
  io::Motion m = io::LoadMotionFile(spec, load);
  m.first_frame = o.start;
  if (m.poses.empty())
    throw InputError("--start", std::to_string(o.start),
                     "the motion " + spec + " has no frames from here on");
  if (subject != "motion") SwapShape(m, who.shape);
  PutOnFloor(m);
  return m;
}

// ---- scene layout -----------------------------------------------------------------------------

// Half extent of the volume's floor rectangle along the unit direction u.
double Support(const Volume& v, const Eigen::Vector2d& u) {
  const Eigen::Vector3d half = 0.5 * v.Size();
  return half.x() * std::abs(u.x()) + half.y() * std::abs(u.y());
}

double YawDeg(const Eigen::Vector2d& u) { return math::RadToDeg(std::atan2(u.y(), u.x())); }

Eigen::Vector2d Rotate(const Eigen::Vector2d& u, double deg) {
  const double a = math::DegToRad(deg);
  return {std::cos(a) * u.x() - std::sin(a) * u.y(), std::sin(a) * u.x() + std::cos(a) * u.y()};
}

// The motion turned by `yaw` (rad) about the vertical through `centre` and moved by `offset`
// (mm, floor plane): the pelvis path is rotated and the heading (BEC.rt, a rotation about the
// world vertical, as the builtin motions' paths use it) turned with it.
io::Motion Relocated(const io::Motion& m, const Eigen::Vector2d& centre, double yaw,
                     const Eigen::Vector2d& offset) {
  io::Motion out = m;
  const int ix = Index(*m.set, "BEC.x"), iy = Index(*m.set, "BEC.y"), irt = Index(*m.set, "BEC.rt");
  UMBRA_CHECK(ix >= 0 && iy >= 0 && irt >= 0, "the motion's set has no root translation");
  const Eigen::Rotation2Dd r(yaw);
  for (Eigen::VectorXd& p : out.poses) {
    const Eigen::Vector2d xy = centre + r * (Eigen::Vector2d(p[ix], p[iy]) - centre) + offset;
    p[ix] = xy.x();
    p[iy] = xy.y();
    p[irt] += yaw;
  }
  return out;
}

std::string SafeName(const std::string& name, int index) {
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-';
  });
  return ok ? name : "camera" + std::to_string(index + 1);
}

}  // namespace

// ---- Impl ------------------------------------------------------------------------------------

struct Studio::Impl {
  StudioOptions o;
  double setup_seconds = 0;
  bool realistic = false;
  std::string subject;
  ChosenShape who;
  io::Motion truth;
  std::unique_ptr<body::BodyModel> model;
  Appearance look;
  bool has_person = false;
  io::Motion person_motion;
  std::unique_ptr<body::BodyModel> person_model;
  Appearance person_look;
  // People 2.. of a capture of several subjects (options.people).
  struct Other {
    std::string name;
    ChosenShape who;
    io::Motion motion;
    std::unique_ptr<body::BodyModel> model;
    Appearance look;
    std::uint8_t label = kLabelPeople;
  };
  std::vector<Other> others;
  io::DynamicObject dynamic;
  int dynamic_part = -1;
  Volume volume;
  camera::Rig rig;
  StaticScene scene;
  std::vector<Canvas> static_canvas;
  std::vector<cv::Mat> vignette;  // CV_32F per camera
  struct CameraResponse {
    double gain_amplitude, gain_period, gain_phase;
    cv::Vec3f white_balance;
  };
  std::vector<CameraResponse> response;
  io::Capture capture;
  std::vector<std::string> warnings;
  std::vector<std::string> dir_names;  // per camera: file-system safe names

  struct Geometry {
    std::vector<Eigen::Vector3f> subject, subject_normals;
    std::vector<Eigen::Vector3f> person, person_normals;
    Mesh object;  // door or carried box; empty when none
    std::vector<std::vector<Eigen::Vector3f>> others, others_normals;  // people 2..
  };

  Geometry FrameGeometry(int index) const {
    Geometry g;
    body::PoseState state(*model);
    state.Update(truth.set->ToAngles(truth.poses[index]));
    PosedVertices(state, look.local_vertices, g.subject, realistic ? &look.local_normals : nullptr,
                  &g.subject_normals);
    if (has_person) {
      body::PoseState p(*person_model);
      p.Update(person_motion.set->ToAngles(person_motion.poses[index]));
      PosedVertices(p, person_look.local_vertices, g.person,
                    realistic ? &person_look.local_normals : nullptr, &g.person_normals);
    }
    g.others.resize(others.size());
    g.others_normals.resize(others.size());
    for (std::size_t k = 0; k < others.size(); ++k) {
      body::PoseState p(*others[k].model);
      p.Update(others[k].motion.set->ToAngles(others[k].motion.poses[index]));
      PosedVertices(p, others[k].look.local_vertices, g.others[k],
                    realistic ? &others[k].look.local_normals : nullptr, &g.others_normals[k]);
    }
    const double t = (truth.first_frame + index) / truth.fps;
    if (dynamic.type == "door") {
      g.object = BoxMesh(DoorPose(dynamic, t), dynamic.size, MaterialAlbedo(Material::kWhite),
                         scene.light, kLabelDynamic);
    } else if (dynamic.type == "box") {
      Eigen::Isometry3d pose = state.frame(dynamic_part);
      pose.translation() += pose.linear() * dynamic.offset;
      g.object = BoxMesh(pose, dynamic.size, cv::Vec3f(60, 140, 190), scene.light, kLabelDynamic);
    }
    return g;
  }

  // Per-thread buffers, reused from view to view: fresh multi-megabyte allocations per view
  // cost more in page faults than the rendering itself.
  struct Scratch {
    Canvas canvas;
    cv::Mat shadow, image, noise;
  };
  static Scratch& ThreadScratch() {
    static thread_local Scratch scratch;
    return scratch;
  }

  // The floor-projected silhouette of every shadow caster, blurred, into `mask` (CV_8U).
  void ShadowMask(const camera::Camera& cam, const Geometry& g, cv::Mat& mask) const {
    mask.create(cam.height(), cam.width(), CV_8U);
    mask.setTo(0);
    const Eigen::Vector3f l = scene.light.cast<float>();
    auto cast = [&](const std::vector<Eigen::Vector3f>& verts,
                    const std::vector<Eigen::Vector3i>& tris) {
      std::vector<Eigen::Vector3f> floor(verts.size());
      for (std::size_t i = 0; i < verts.size(); ++i)
        floor[i] = verts[i] - (verts[i].z() / l.z()) * l;
      DrawSilhouette(cam, floor, tris, mask);
    };
    cast(g.subject, model->surface().triangles);
    if (has_person) cast(g.person, person_model->surface().triangles);
    for (std::size_t k = 0; k < others.size(); ++k)
      cast(g.others[k], others[k].model->surface().triangles);
    if (!g.object.vertices.empty()) cast(g.object.vertices, g.object.triangles);
    const cv::Rect box = cv::boundingRect(mask);
    if (box.area() == 0) return;
    const double sigma = 1.2 + 1.8 * cam.width() / 384.0;
    const int pad = static_cast<int>(std::ceil(3 * sigma)) + 1;
    const cv::Rect roi = (box + cv::Size(2 * pad, 2 * pad)) - cv::Point(pad, pad);
    const cv::Rect clipped = roi & cv::Rect(0, 0, mask.cols, mask.rows);
    cv::Mat sub = mask(clipped);
    cv::GaussianBlur(sub, sub, cv::Size(0, 0), sigma);
  }

  // Colour canvas -> camera image: white balance, gain drift, vignetting, optics blur, noise.
  cv::Mat Expose(const Canvas& canvas, int cam, int time_index) const {
    const CameraResponse& r = response[cam];
    const double gain =
        1.0 +
        r.gain_amplitude * std::sin(2 * math::kPi * time_index / r.gain_period + r.gain_phase);
    const cv::Vec3f scale = r.white_balance * static_cast<float>(gain);
    Scratch& scratch = ThreadScratch();
    cv::Mat& img = scratch.image;
    img.create(canvas.height, canvas.width, CV_32FC3);
    const float* v = vignette[cam].ptr<float>();
    cv::Vec3f* out = img.ptr<cv::Vec3f>();
    for (std::size_t i = 0; i < canvas.colour.size(); ++i)
      out[i] = canvas.colour[i].mul(scale) * v[i];
    cv::GaussianBlur(img, img, cv::Size(3, 3), 0.7);
    cv::Mat& noise = scratch.noise;
    noise.create(img.size(), CV_32FC3);
    cv::RNG rng(MixSeeds(o.seed, 0x4015E,
                         MixSeeds(static_cast<std::uint64_t>(cam),
                                  static_cast<std::uint64_t>(time_index + 1000000))));
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(kNoiseSigma));
    img += noise;
    cv::Mat out8;
    img.convertTo(out8, CV_8UC3);
    return out8;
  }

  StudioView RenderView(const Geometry& g, int cam, int time_index) const {
    const camera::Camera& camera = rig[cam];
    Canvas& canvas = ThreadScratch().canvas;
    const Canvas& empty = static_canvas[cam];
    canvas.width = empty.width;
    canvas.height = empty.height;
    canvas.depth.assign(empty.depth.begin(), empty.depth.end());
    canvas.label.assign(empty.label.begin(), empty.label.end());
    canvas.colour.assign(empty.colour.begin(), empty.colour.end());
    if (realistic) {
      cv::Mat& shadow = ThreadScratch().shadow;
      ShadowMask(camera, g, shadow);
      const std::uint8_t* s = shadow.ptr<std::uint8_t>();
      for (std::size_t i = 0; i < canvas.label.size(); ++i)
        if (s[i] && canvas.label[i] == kLabelFloor)
          canvas.colour[i] *= static_cast<float>(1.0 - kShadowStrength * s[i] / 255.0);
    }
    DrawMesh(camera,
             realistic ? PersonMesh(g.subject, g.subject_normals, model->surface(), look.albedo,
                                    scene.light, kLabelSubject)
                       : Mesh{g.subject, model->surface().triangles, {}, {}, kLabelSubject},
             canvas);
    if (has_person)
      DrawMesh(camera,
               realistic ? PersonMesh(g.person, g.person_normals, person_model->surface(),
                                      person_look.albedo, scene.light, kLabelPerson)
                         : Mesh{g.person, person_model->surface().triangles, {}, {}, kLabelPerson},
               canvas);
    for (std::size_t k = 0; k < others.size(); ++k) {
      const Other& who = others[k];
      DrawMesh(camera,
               realistic ? PersonMesh(g.others[k], g.others_normals[k], who.model->surface(),
                                      who.look.albedo, scene.light, Label(who.label))
                         : Mesh{g.others[k], who.model->surface().triangles, {}, {}, who.label},
               canvas);
    }
    if (!g.object.vertices.empty()) DrawMesh(camera, g.object, canvas);
    StudioView view;
    view.labels = canvas.LabelImage();
    view.silhouette = canvas.Mask({kLabelSubject, kLabelPerson, kLabelDynamic});
    for (const Other& who : others) view.silhouette.setTo(255, view.labels == who.label);
    view.image = realistic ? Expose(canvas, cam, time_index) : view.silhouette.clone();
    return view;
  }

  void Build();
  void BuildOthers();
  void BuildScene();
  void BuildCapture();
};

void Studio::Impl::Build() {
  if (o.realism != "clean" && o.realism != "realistic")
    throw InputError("--realism", o.realism, "expected clean or realistic");
  realistic = o.realism == "realistic";
  if (o.occluder != "none" && o.occluder != "table" && o.occluder != "chair")
    throw InputError("--occluder", o.occluder, "expected table, chair or none");
  if (o.dynamic != "none" && o.dynamic != "door" && o.dynamic != "box")
    throw InputError("--dynamic", o.dynamic, "expected door, box or none");
  if (o.start_shape != "true" && o.start_shape != "mean")
    throw InputError("--start-shape", o.start_shape, "expected true or mean");
  if (!(o.fps > 0) || !std::isfinite(o.fps))
    throw InputError("--fps", std::to_string(o.fps), "expected a positive frame rate");
  if (o.frames == 0 || o.frames < -1)
    throw InputError("--frames", std::to_string(o.frames), "expected at least one frame");
  if (o.start < 0) throw InputError("--start", std::to_string(o.start), "expected >= 0");
  if (o.background_frames < 0)
    throw InputError("--background-frames", std::to_string(o.background_frames), "expected >= 0");
  if (o.people < 1 || o.people > 3)
    throw InputError("--people", std::to_string(o.people), "expected 1, 2 or 3 people");
  if (o.people > 1 && o.second_person)
    throw InputError("--people", std::to_string(o.people),
                     "--second-person adds an untracked passer-by; with --people every person is "
                     "a subject: use one of the two");
  // Fail on the rig name before the (possibly slow) motion import.
  std::error_code ec;
  const bool preset = IsRigPreset(o.rig);
  if (!preset && !fs::exists(o.rig, ec)) MakeRigPreset(o.rig, Volume{});  // throws
  if (!preset && o.resolution)
    throw InputError(
        "--resolution", "",
        "only rig presets take a resolution; the calibration " + o.rig + " fixes the image size");

  subject = o.subject.empty() ? (realistic ? "random" : "mean-male") : o.subject;
  who = ChooseShape(o, subject);
  truth = LoadMotion(o, subject, who);
  if (subject == "motion") who.description = "the motion file's own shape";
  model = std::make_unique<body::BodyModel>(truth.shape);
  look =
      realistic ? ClothedAppearance(*model, MixSeeds(o.seed, 0xC1074E5)) : PlainAppearance(*model);

  if (o.dynamic == "box") {
    dynamic.type = "box";
    dynamic.attached_to = "HAR";
    dynamic_part = body::kHAR;
    dynamic.offset = Eigen::Vector3d(0.5 * truth.shape.lengths[41], 0, 0);  // mid-hand (l42)
    dynamic.size = Eigen::Vector3d(220, 170, 240);
  }
  if (o.people > 1) BuildOthers();

  // The capture volume: every drawn vertex of the clip (and the carried box).
  volume.min = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  volume.max = -volume.min;
  for (int k = 0; k < truth.num_frames(); ++k) {
    const Geometry g = FrameGeometry(k);
    for (const Eigen::Vector3f& v : g.subject) volume.Extend(v.cast<double>());
    for (const Eigen::Vector3f& v : g.object.vertices) volume.Extend(v.cast<double>());
    for (const auto& person : g.others)
      for (const Eigen::Vector3f& v : person) volume.Extend(v.cast<double>());
  }
  volume = volume.Grown(kVolumeMarginMm);

  if (preset) {
    rig = MakeRigPreset(o.rig, volume, o.resolution);
  } else {
    rig = camera::ReadRig(o.rig);
    for (const camera::Camera& c : rig)
      if (c.width() != rig[0].width() || c.height() != rig[0].height())
        throw InputError("--rig", o.rig, "all cameras of a simulated capture need one size");
    const double margin = VolumeViewMarginPx(rig, volume);
    if (margin < 0)
      warnings.push_back("the capture volume leaves the view of at least one camera of " + o.rig +
                         ": the subject may be cut off");
  }
  BuildScene();
  BuildCapture();
}

void Studio::Impl::BuildOthers() {
  // Where the first person walks: the mean of its pelvis path and its direction of travel.
  const ParameterSet& set = *truth.set;
  const int ix = set.Find("BEC.x"), iy = set.Find("BEC.y");
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::VectorXd& p : truth.poses) centre += Eigen::Vector2d(p[ix], p[iy]);
  centre /= std::max(1, truth.num_frames());
  Eigen::Vector2d travel = Eigen::Vector2d(truth.poses.back()[ix], truth.poses.back()[iy]) -
                           Eigen::Vector2d(truth.poses.front()[ix], truth.poses.front()[iy]);
  travel = travel.norm() > 300 ? travel.normalized() : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d side(-travel.y(), travel.x());
  for (int k = 1; k < o.people; ++k) {
    Other p;
    p.name = "person" + std::to_string(k + 1);
    p.label = static_cast<std::uint8_t>(kLabelPeople + k - 1);
    // Another body of the other sex first, then of the first's (shapes and clothes differ).
    const std::string sex = (k % 2 == 1) == (who.sex == "male") ? "female" : "male";
    std::mt19937_64 rng = Rng(o.seed, 0x9E0F1E + k);
    p.who.shape = body::ShapeSpace::Builtin(sex).Sample(rng, 0.8);
    p.who.sex = sex;
    p.who.description = "random " + sex + " (person " + std::to_string(k + 1) + ")";
    p.model = std::make_unique<body::BodyModel>(p.who.shape);
    io::Motion m = truth;
    SwapShape(m, p.who.shape);
    PutOnFloor(m);
    // person2 walks the other way 0.7 m beside the first's line: they pass each other at
    // mid-clip, overlapping in the cameras that look along the gap; person3 crosses the line,
    // 0.9 m behind the meeting point, so it meets both soon after.
    if (k == 1)
      p.motion = Relocated(m, centre, math::kPi, 700.0 * side);
    else
      p.motion = Relocated(m, centre, 0.5 * math::kPi, -900.0 * travel);
    p.motion.first_frame = truth.first_frame;
    if (realistic) {
      // Clothes that differ from everyone's so far, shirt and trousers (the appearance models
      // tell people apart by them, 5.3.4): the first draw whose colours nobody wears yet.
      auto garment = [](const Appearance& look, const char* what) {
        const std::size_t at = look.description.find(what);
        return at == std::string::npos ? std::string() : look.description.substr(at, 18);
      };
      for (int attempt = 0; attempt < 32; ++attempt) {
        p.look = ClothedAppearance(*p.model, MixSeeds(o.seed, 0xC1074E5 + 977 * k, attempt));
        bool distinct = garment(p.look, "shirt") != garment(look, "shirt") &&
                        garment(p.look, "trousers") != garment(look, "trousers");
        for (const Other& q : others)
          distinct = distinct && garment(p.look, "shirt") != garment(q.look, "shirt") &&
                     garment(p.look, "trousers") != garment(q.look, "trousers");
        if (distinct) break;
      }
    } else {
      p.look = PlainAppearance(*p.model);
    }
    others.push_back(std::move(p));
  }
}

void Studio::Impl::BuildScene() {
  const Eigen::Vector3d c = volume.Centre();
  const Eigen::Vector2d centre = c.head<2>();
  Eigen::Vector2d u1 = (rig[0].Centre().head<2>() - centre);
  u1 = u1.norm() > 1e-9 ? u1.normalized() : Eigen::Vector2d(1, 0);
  scene.seed = MixSeeds(o.seed, 0x5CE4E);
  scene.textured = realistic;
  scene.room = MakeRoom(rig, volume);

  // Static occluder between the volume and the first camera, its long side across the view.
  if (o.occluder == "table") {
    SolidBox table;
    table.box = {"table", Eigen::Vector3d::Zero(), Eigen::Vector3d(1200, 700, 750),
                 YawDeg(u1) - 90.0};
    const Eigen::Vector2d p = centre + u1 * (Support(volume, u1) + 350.0 + 100.0);
    table.box.centre = Eigen::Vector3d(p.x(), p.y(), 375.0);
    table.material = Material::kWood;
    table.label = kLabelOccluder;
    scene.boxes.push_back(table);
  } else if (o.occluder == "chair") {
    const Eigen::Vector2d p = centre + u1 * (Support(volume, u1) + 225.0 + 100.0);
    SolidBox seat;
    seat.box = {"chair seat", Eigen::Vector3d(p.x(), p.y(), 225.0), Eigen::Vector3d(450, 450, 450),
                YawDeg(u1) - 90.0};
    seat.material = Material::kDarkWood;
    seat.label = kLabelOccluder;
    SolidBox back = seat;
    const Eigen::Vector2d q = p - u1 * 195.0;  // backrest on the subject's side
    back.box = {"chair back", Eigen::Vector3d(q.x(), q.y(), 700.0), Eigen::Vector3d(450, 60, 500),
                YawDeg(u1) - 90.0};
    scene.boxes.push_back(seat);
    scene.boxes.push_back(back);
  }
  const std::size_t num_occluder_boxes = scene.boxes.size();

  // The door: hinged beside the volume, swinging away from it.
  const Eigen::Vector2d ud = Rotate(u1, 100.0);
  if (o.dynamic == "door") {
    dynamic.type = "door";
    const Eigen::Vector2d h = centre + ud * (Support(volume, ud) + 1200.0);
    dynamic.hinge = Eigen::Vector3d(h.x(), h.y(), 0.0);
    dynamic.size = Eigen::Vector3d(900, 40, 2000);
    dynamic.closed_yaw_deg = YawDeg(u1);
    dynamic.swing_deg = 70.0;
    dynamic.period_s = 4.0;
  }

  // The second person: another body walking along a line behind the volume (seen from the first
  // camera), halfway along it at mid-clip.
  Eigen::Vector2d line_point = Eigen::Vector2d::Zero(), line_dir = Eigen::Vector2d::Zero();
  if (o.second_person) {
    has_person = true;
    const std::string sex = who.sex == "male" ? "female" : "male";
    std::mt19937_64 rng = Rng(o.seed, 0x9E450);
    const body::Shape shape = body::ShapeSpace::Builtin(sex).Sample(rng, 0.7);
    person_model = std::make_unique<body::BodyModel>(shape);
    line_point = centre - u1 * (Support(volume, u1) + 800.0);
    line_dir = Rotate(u1, 90.0);
    BuiltinMotionOptions b;
    b.fps = truth.fps;
    b.frames = truth.num_frames();
    b.from = line_point - line_dir * 1000.0;
    b.to = line_point + line_dir * 1000.0;
    person_motion = MakeBuiltinMotion("walk-line", shape, b);
    person_motion.first_frame = truth.first_frame;
    const ParameterSet& set = *person_motion.set;
    const int ix = set.Find("BEC.x"), iy = set.Find("BEC.y");
    const Eigen::Vector2d mid =
        0.5 * (Eigen::Vector2d(person_motion.poses.front()[ix], person_motion.poses.front()[iy]) +
               Eigen::Vector2d(person_motion.poses.back()[ix], person_motion.poses.back()[iy]));
    for (Eigen::VectorXd& p : person_motion.poses) {
      p[ix] += line_point.x() - mid.x();
      p[iy] += line_point.y() - mid.y();
    }
    person_look = realistic ? ClothedAppearance(*person_model, MixSeeds(o.seed, 0x9E4501))
                            : PlainAppearance(*person_model);
  }

  // Furniture against the walls (realistic only), never between a camera and the volume.
  if (realistic) {
    struct Kind {
      const char* name;
      Eigen::Vector3d size;
      Material material;
    };
    const std::vector<Kind> kinds = {{"cupboard", {900, 500, 1900}, Material::kDarkWood},
                                     {"shelf", {1000, 350, 1100}, Material::kWood},
                                     {"sideboard", {1500, 450, 800}, Material::kWhite},
                                     {"cabinet", {450, 450, 1000}, Material::kGreen}};
    std::vector<Eigen::Vector3d> samples;
    for (int i = 0; i < 27; ++i)
      samples.push_back(volume.min +
                        Eigen::Vector3d(i % 3, (i / 3) % 3, i / 9).cwiseProduct(volume.Size()) /
                            2.0);
    const Room& room = scene.room;
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      for (int attempt = 0; attempt < 12; ++attempt) {
        const std::uint64_t h = MixSeeds(o.seed, 0xF0E1 + k, attempt);
        const int wall = static_cast<int>(h % 4);
        const Kind& kind = kinds[k];
        const double along = UnitFromHash(MixSeeds(h, 1));
        SolidBox b;
        b.material = kind.material;
        b.label = kLabelFurniture;
        b.box.name = kind.name;
        b.box.size = kind.size;
        const double w = kind.size.x(), d = kind.size.y();
        if (wall < 2) {  // x = min / max, the box's width along y
          const double y = room.min.y() + w / 2 + along * (room.max.y() - room.min.y() - w);
          const double x = wall == 0 ? room.min.x() + d / 2 + 10 : room.max.x() - d / 2 - 10;
          b.box.centre = {x, y, kind.size.z() / 2};
          b.box.yaw_deg = 90.0;
        } else {
          const double x = room.min.x() + w / 2 + along * (room.max.x() - room.min.x() - w);
          const double y = wall == 2 ? room.min.y() + d / 2 + 10 : room.max.y() - d / 2 - 10;
          b.box.centre = {x, y, kind.size.z() / 2};
          b.box.yaw_deg = 0.0;
        }
        const double radius = 0.5 * kind.size.head<2>().norm();
        bool ok = true;
        for (const camera::Camera& cam : rig) {
          // Not right in front of a lens, and never between a camera and the volume.
          if (SegmentHitsBox(cam.Centre(), cam.Centre() + Eigen::Vector3d(0, 0, 1), b.box, 1500.0))
            ok = false;
          for (const Eigen::Vector3d& s : samples)
            if (ok && SegmentHitsBox(cam.Centre(), s, b.box, 80.0)) ok = false;
        }
        for (const SolidBox& other : scene.boxes)
          if ((other.box.centre - b.box.centre).head<2>().norm() <
              radius + 0.5 * other.box.size.head<2>().norm() + 100)
            ok = false;
        if (dynamic.type == "door" &&
            (dynamic.hinge - b.box.centre).head<2>().norm() < dynamic.size.x() + radius + 200)
          ok = false;
        if (has_person) {
          const Eigen::Vector2d rel = b.box.centre.head<2>() - line_point;
          if (std::abs(rel.x() * line_dir.y() - rel.y() * line_dir.x()) < radius + 600) ok = false;
        }
        if (ok) {
          scene.boxes.push_back(b);
          break;
        }
      }
    }
  }

  // Static renders, the vignetting and the camera response (gain drift, white balance).
  for (int i = 0; i < static_cast<int>(rig.size()); ++i) {
    const camera::Camera& cam = rig[i];
    static_canvas.emplace_back();
    dir_names.push_back(SafeName(cam.name(), i));
    cv::Mat v(cam.height(), cam.width(), CV_32F);
    const double r2max =
        0.25 * (double(cam.width()) * cam.width() + double(cam.height()) * cam.height());
    for (int y = 0; y < cam.height(); ++y)
      for (int x = 0; x < cam.width(); ++x) {
        const double dx = x - cam.cx(), dy = y - cam.cy();
        v.at<float>(y, x) = static_cast<float>(1.0 - 0.18 * (dx * dx + dy * dy) / r2max);
      }
    vignette.push_back(v);
    const std::uint64_t h = MixSeeds(o.seed, 0x6A14, i);
    response.push_back({0.03 + 0.02 * UnitFromHash(MixSeeds(h, 1)),
                        400.0 + 400.0 * UnitFromHash(MixSeeds(h, 2)),
                        2 * math::kPi * UnitFromHash(MixSeeds(h, 3)),
                        cv::Vec3f(static_cast<float>(0.97 + 0.06 * UnitFromHash(MixSeeds(h, 4))),
                                  static_cast<float>(0.97 + 0.06 * UnitFromHash(MixSeeds(h, 5))),
                                  static_cast<float>(0.97 + 0.06 * UnitFromHash(MixSeeds(h, 6))))});
  }
  tbb::parallel_for(0, static_cast<int>(rig.size()),
                    [&](int i) { RenderStatic(rig[i], scene, static_canvas[i]); });

  // Record the layers.
  io::SceneLayers& layers = capture.scene;
  layers.light_direction = scene.light;
  layers.occluder = o.occluder;
  for (std::size_t i = 0; i < scene.boxes.size(); ++i)
    (i < num_occluder_boxes ? layers.occluder_boxes : layers.furniture)
        .push_back(scene.boxes[i].box);
  layers.dynamic = dynamic;
  layers.second_person = has_person;
  if (has_person) layers.second_person_motion = "groundtruth/second_person.json";
}

void Studio::Impl::BuildCapture() {
  io::Capture& c = capture;
  c.fps = truth.fps;
  c.first_frame = truth.first_frame;
  c.frame_count = truth.num_frames();
  c.width = rig[0].width();
  c.height = rig[0].height();
  c.realism = o.realism;
  c.seed = o.seed;
  c.generator = o.generator.empty() ? "umbra simulate" : o.generator;
  c.rig_calibration = "calibration/Calib.toml";
  c.rig = rig;
  const std::string ext = realistic ? "jpg" : "png";
  for (std::size_t i = 0; i < rig.size(); ++i) {
    const camera::Camera& cam = rig[i];
    const std::string& d = dir_names[i];
    io::CaptureCamera cc;
    cc.name = cam.name();
    cc.calibration = "calibration/" + d + ".xml";
    cc.images = "images/" + d + "/%06d." + ext;
    cc.silhouettes = "groundtruth/silhouettes/" + d + "/%06d.png";
    if (realistic) cc.labels = "groundtruth/labels/" + d + "/%06d.png";
    if (o.background_frames > 0) {
      cc.background = "background/" + d + "/%06d." + ext;
      cc.background_frames = o.background_frames;
    }
    // Blocking polygons: the convex hull of each occluder box's projection (thesis 5.2).
    for (const io::CaptureBox& box : c.scene.occluder_boxes) {
      std::vector<cv::Point2f> pts;
      bool in_front = true;
      for (const Eigen::Vector3d& p : BoxCorners(box)) {
        if (!cam.Projectable(p)) in_front = false;
        const Eigen::Vector2d px = cam.Project(p);
        pts.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
      }
      if (!in_front) continue;
      std::vector<cv::Point2f> hull;
      cv::convexHull(pts, hull);
      std::vector<Eigen::Vector2d> poly;
      for (const cv::Point2f& p : hull)
        poly.emplace_back(std::round(p.x * 100.0) / 100.0, std::round(p.y * 100.0) / 100.0);
      cc.blocking.push_back(poly);
    }
    c.cameras.push_back(cc);
  }
  io::CaptureSubject s;
  s.name = "subject";
  if (o.start_shape == "true") {
    s.shape_file = "groundtruth/shape.json";
    s.shape = truth.shape;
  } else {
    s.shape_file = "subject/start_shape.json";
    s.shape = who.sex == "female" ? body::ShapeSpace::Builtin("female").MeanShape()
                                  : body::Shape::MeanMale();
  }
  s.initial_set = std::string(truth.set->name());
  s.initial_values = io::PoseToFileUnits(*truth.set, truth.poses[0]);
  if (!others.empty()) s.name = "person1";
  c.subjects.push_back(s);
  for (const Other& p : others) {
    io::CaptureSubject q;
    q.name = p.name;
    if (o.start_shape == "true") {
      q.shape_file = "groundtruth/" + p.name + "/shape.json";
      q.shape = p.motion.shape;
    } else {
      q.shape_file = "subject/" + p.name + "_start_shape.json";
      q.shape = p.who.sex == "female" ? body::ShapeSpace::Builtin("female").MeanShape()
                                      : body::Shape::MeanMale();
    }
    q.initial_set = std::string(p.motion.set->name());
    q.initial_values = io::PoseToFileUnits(*p.motion.set, p.motion.poses[0]);
    c.subjects.push_back(q);
  }
  c.groundtruth.joints = "groundtruth/joints.csv";
  c.groundtruth.motion = "groundtruth/motion.json";
  c.groundtruth.shape = "groundtruth/shape.json";
  std::string notes = "subject: " + who.description + ", motion " + o.motion + ". ";
  if (realistic)
    notes +=
        "Rendered with loose clothes: clothing slices widened 5-15 % "
        "(groundtruth/rendered_shape.json) plus a +-4 % radial wave; " +
        look.description + ".";
  else
    notes += "Images are the true silhouettes of the subject's shape (thesis 4.6.1).";
  if (!others.empty()) {
    notes += " " + std::to_string(o.people) +
             " people, one subject each (person1 is groundtruth/joints.csv; every person's ground "
             "truth is in groundtruth/<subject>/):";
    for (const Other& p : others)
      notes += " " + p.name + " " + p.who.description + ", " +
               (realistic ? p.look.description : std::string("plain")) + ";";
  }
  c.groundtruth.notes = notes;
}

// ---- Studio -----------------------------------------------------------------------------------

Studio::Studio(const StudioOptions& options) : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->o = options;
  impl_->Build();
  impl_->setup_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Studio::~Studio() = default;

const StudioOptions& Studio::options() const { return impl_->o; }
const camera::Rig& Studio::rig() const { return impl_->rig; }
const io::Motion& Studio::truth() const { return impl_->truth; }
const Volume& Studio::volume() const { return impl_->volume; }
int Studio::num_frames() const { return impl_->truth.num_frames(); }
const io::Capture& Studio::capture() const { return impl_->capture; }

std::array<Eigen::Vector3d, body::kNumJointPoints> Studio::TrueJoints(int index, int person) const {
  UMBRA_CHECK(index >= 0 && index < num_frames(), "frame index out of range");
  UMBRA_CHECK(person >= 0 && person <= static_cast<int>(impl_->others.size()),
              "person out of range");
  const body::BodyModel& model = person == 0 ? *impl_->model : *impl_->others[person - 1].model;
  const io::Motion& motion = PersonTruth(person);
  body::PoseState state(model);
  state.Update(motion.set->ToAngles(motion.poses[index]));
  return state.JointPoints();
}

const io::Motion& Studio::PersonTruth(int person) const {
  UMBRA_CHECK(person >= 0 && person <= static_cast<int>(impl_->others.size()),
              "person out of range");
  return person == 0 ? impl_->truth : impl_->others[person - 1].motion;
}

StudioView Studio::Render(int index, int camera) const {
  UMBRA_CHECK(index >= 0 && index < num_frames(), "frame index out of range");
  UMBRA_CHECK(camera >= 0 && camera < static_cast<int>(rig().size()), "camera out of range");
  return impl_->RenderView(impl_->FrameGeometry(index), camera, index);
}

StudioView Studio::RenderBackground(int index, int camera) const {
  const Impl& m = *impl_;
  StudioView view;
  const Canvas& canvas = m.static_canvas[camera];
  view.labels = canvas.LabelImage();
  view.silhouette = cv::Mat(canvas.height, canvas.width, CV_8U, cv::Scalar(0));
  // The clip is recorded just before the sequence: time indices -N .. -1.
  const int time_index = index - m.o.background_frames;
  view.image = m.realistic ? m.Expose(canvas, camera, time_index) : view.silhouette.clone();
  return view;
}

namespace {

void Save(const fs::path& path, const cv::Mat& image) {
  std::vector<int> params;
  if (path.extension() == ".jpg") params = {cv::IMWRITE_JPEG_QUALITY, kJpegQuality};
  if (path.extension() == ".png") params = {cv::IMWRITE_PNG_COMPRESSION, 1};
  image::WriteImageAtomically(path, image, params);
}

// Prepares the output folder: it must not exist, be empty, or hold an earlier capture.
void PrepareOutput(const fs::path& out) {
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec))
      throw InputError("--out", out.string(), "exists and is not a folder");
    const bool empty = fs::is_empty(out, ec);
    if (!empty && !fs::exists(out / "capture.toml", ec))
      throw InputError("--out", out.string(),
                       "folder is not empty and holds no capture.toml: refusing to write into it");
    for (const char* sub : {"images", "background", "groundtruth", "calibration", "subject"})
      fs::remove_all(out / sub, ec);
    fs::remove(out / "capture.toml", ec);
  }
  fs::create_directories(out, ec);
  if (ec) throw InputError("--out", out.string(), "cannot create the folder: " + ec.message());
}

}  // namespace

StudioSummary Studio::Write(const fs::path& out) const {
  const auto t0 = std::chrono::steady_clock::now();
  const Impl& m = *impl_;
  PrepareOutput(out);
  io::WriteCapture(m.capture, out);
  const fs::path gt = out / "groundtruth";
  // WriteCapture made it only when the subject's starting shape is the true one.
  std::error_code gt_ec;
  fs::create_directories(gt, gt_ec);
  io::WriteMotion(gt / "motion.json", m.truth);
  io::WriteJointTrack(gt / "joints.csv", io::ComputeJointTrack(m.truth));
  io::WriteShapeFile(gt / "shape.json", m.truth.shape);
  if (m.realistic) {
    body::Shape rendered = m.truth.shape;
    rendered.slice_scales = m.look.slice_scales;
    io::WriteShapeFile(gt / "rendered_shape.json", rendered);
  }
  if (m.has_person) io::WriteMotion(gt / "second_person.json", m.person_motion);
  if (!m.others.empty()) {
    auto write_person = [&](const std::string& name, const io::Motion& motion) {
      fs::create_directories(gt / name);
      io::WriteMotion(gt / name / "motion.json", motion);
      io::WriteJointTrack(gt / name / "joints.csv", io::ComputeJointTrack(motion));
      io::WriteShapeFile(gt / name / "shape.json", motion.shape);
    };
    write_person("person1", m.truth);
    for (const Impl::Other& p : m.others) write_person(p.name, p.motion);
  }
  for (std::size_t i = 0; i < m.capture.cameras.size(); ++i) {
    const io::CaptureCamera& cc = m.capture.cameras[i];
    std::error_code ec;
    for (const std::string& pattern : {cc.images, cc.silhouettes, cc.labels, cc.background})
      if (!pattern.empty())
        fs::create_directories((out / io::FormatFramePath(pattern, 0)).parent_path(), ec);
  }

  const int cams = static_cast<int>(m.rig.size());
  const int total = num_frames() + m.o.background_frames;
  std::atomic<int> done{0};
  // Background clips, then the frames; each (frame, camera) has its own random stream, so the
  // files do not depend on the order or the number of threads.
  const int batch = 8;
  auto report = [&](int d) {
    if (m.o.progress) m.o.progress("rendering", d, total);
  };
  for (int b0 = 0; b0 < m.o.background_frames; b0 += batch) {
    const int b1 = std::min(m.o.background_frames, b0 + batch);
    tbb::parallel_for(b0, b1, [&](int k) {
      for (int c = 0; c < cams; ++c)
        Save(out / io::FormatFramePath(m.capture.cameras[c].background, k),
             RenderBackground(k, c).image);
      ++done;
    });
    report(done);
  }
  for (int f0 = 0; f0 < num_frames(); f0 += batch) {
    const int f1 = std::min(num_frames(), f0 + batch);
    tbb::parallel_for(f0, f1, [&](int k) {
      const Impl::Geometry g = m.FrameGeometry(k);
      const int frame = m.truth.first_frame + k;
      for (int c = 0; c < cams; ++c) {
        const StudioView v = m.RenderView(g, c, k);
        const io::CaptureCamera& cc = m.capture.cameras[c];
        Save(out / io::FormatFramePath(cc.images, frame), v.image);
        Save(out / io::FormatFramePath(cc.silhouettes, frame), v.silhouette);
        if (!cc.labels.empty()) Save(out / io::FormatFramePath(cc.labels, frame), v.labels);
      }
      ++done;
    });
    report(done);
  }

  // The result must be a valid capture.
  const io::Capture check = io::ReadCapture(out);
  io::ValidateCapture(check);

  StudioSummary s;
  s.capture = out / "capture.toml";
  s.frames = num_frames();
  s.cameras = cams;
  s.width = m.capture.width;
  s.height = m.capture.height;
  s.subject = m.who.description;
  s.stature_mm = body::NullPoseStature(*m.model);
  s.volume = m.volume;
  s.view_margin_px = VolumeViewMarginPx(m.rig, m.volume);
  s.realism = m.o.realism;
  s.setup_seconds = m.setup_seconds;
  s.write_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.warnings = m.warnings;
  return s;
}

nlohmann::json ToJson(const StudioSummary& s) {
  return {{"capture", s.capture.string()},
          {"frames", s.frames},
          {"cameras", s.cameras},
          {"image_size", {s.width, s.height}},
          {"realism", s.realism},
          {"subject", s.subject},
          {"stature_mm", s.stature_mm},
          {"volume_min_mm", {s.volume.min.x(), s.volume.min.y(), s.volume.min.z()}},
          {"volume_max_mm", {s.volume.max.x(), s.volume.max.y(), s.volume.max.z()}},
          {"view_margin_px", s.view_margin_px},
          {"setup_s", s.setup_seconds},
          {"write_s", s.write_seconds},
          {"frames_per_s", s.frames / std::max(1e-9, s.write_seconds)},
          {"warnings", s.warnings}};
}

StudioSummary Simulate(const StudioOptions& options, const fs::path& out) {
  return Studio(options).Write(out);
}

fs::path DefaultAnsurDir() {
  std::vector<fs::path> candidates;
  if (const char* shared = std::getenv("UMBRA_SHARED_DIR"))
    candidates.push_back(fs::path(shared) / "data" / "anthropometry");
  candidates.push_back(fs::path("..") / "shared" / "data" / "anthropometry");
  // This file is <repo>/src/umbra/sim/studio.cc; the shared folder sits next to <repo>.
  const fs::path repo = fs::path(__FILE__).parent_path().parent_path().parent_path().parent_path();
  candidates.push_back(repo.parent_path() / "shared" / "data" / "anthropometry");
  std::error_code ec;
  for (const fs::path& p : candidates)
    if (fs::is_directory(p, ec)) return p;
  return candidates.front();
}

}  // namespace umbra::sim
