// Reading and writing camera calibrations: OpenCV FileStorage (one camera), EasyMocap
// intri.yml/extri.yml and Pose2Sim Calib.toml (whole rigs).
//
// All extrinsics are world -> camera (x_cam = R x_world + t), as in all three formats; umbra
// keeps t in millimetres, so formats that store metres (EasyMocap, Pose2Sim) are scaled by 1000
// on reading and by 1/1000 on writing. Every reader throws umbra::InputError for anything wrong
// with a file: its message names the file, the key (or line) and what was expected. Writers
// throw InputError when the file cannot be written or a camera cannot be expressed.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "umbra/camera/camera.h"
#include "umbra/camera/rig.h"

namespace umbra::camera {

struct ImageSize {
  int width = 0;
  int height = 0;
};

// One camera from an OpenCV FileStorage file (XML, YAML or JSON), in either spelling:
//   camera_matrix, distortion_coefficients, rotation_vectors, translation_vectors  (config.xml)
//   CameraMatrix,  DistortionCoeffs,        Rotation,         Translation          (config_alt)
// The camera matrix is 3x3 without skew; distortion has 4 or 5 coefficients (k1 k2 p1 p2 [k3];
// longer OpenCV vectors are accepted when the extra terms are zero); rotation is a 3-element
// Rodrigues vector (or a 3x3 rotation matrix); translation is 3 elements in mm. Any numeric dt
// is accepted.
// Image size: the file's image_width / image_height if present, otherwise `image_size`; it is an
// error if neither is there, or if both are and they disagree.
// Name: `name` if not empty, else the file's camera_name, else the file stem.
Camera ReadOpenCvCalibration(const std::filesystem::path& path,
                             std::optional<ImageSize> image_size = std::nullopt,
                             const std::string& name = "");

// Writes `camera` in the config.xml spelling plus image_width, image_height and camera_name, at
// full double precision. The format follows the extension: .xml, .yml/.yaml or .json.
void WriteOpenCvCalibration(const std::filesystem::path& path, const Camera& camera);

// A rig from EasyMocap's intri.yml (names, K_<n>, dist_<n> (or D_<n>), optional H_<n>, W_<n>)
// and extri.yml (names, R_<n> Rodrigues, Rot_<n> 3x3, T_<n> in METRES). R_ is used when present
// (as EasyMocap does), else Rot_; when both are present they must agree. Image size from
// H_/W_, else `image_size`, else an error. Camera order is that of intri's `names`.
Rig ReadEasyMocap(const std::filesystem::path& intri_path, const std::filesystem::path& extri_path,
                  std::optional<ImageSize> image_size = std::nullopt);
// Writes both files (T in metres, H_/W_ included). Camera names may hold only letters, digits,
// '-' and '_' (they become FileStorage keys); anything else throws InputError.
void WriteEasyMocap(const std::filesystem::path& intri_path,
                    const std::filesystem::path& extri_path, const Rig& rig);

// A rig from a Pose2Sim Calib.toml: one table per camera (any name but [metadata]) with name,
// size = [w, h], matrix = 3x3, distortions = [k1, k2, p1, p2] (a 5th, k3, is accepted),
// rotation = Rodrigues [rx, ry, rz], translation = [x, y, z] in METRES, fisheye = false
// (fisheye cameras and moving cameras are rejected). Cameras keep the file's order.
Rig ReadPose2Sim(const std::filesystem::path& path);
// Writes [cam_01] ... tables in rig order plus [metadata]; distortions has 4 entries, or 5 when
// k3 != 0 (Pose2Sim hands the list to OpenCV, which takes either).
void WritePose2Sim(const std::filesystem::path& path, const Rig& rig);

// Any of the above, chosen from the path:
//  * a directory holding intri.yml and extri.yml: EasyMocap;
//  * a directory of camera folders each holding config.xml (e.g. uu-seated/cam1..cam4): one
//    camera per folder, named after it, in natural order (cam2 before cam10);
//  * a .toml file: Pose2Sim;
//  * a FileStorage file (.xml/.yml/.yaml/.json) whose name contains "intri" or "extri", or which
//    has a `names` list: EasyMocap, with the other file found beside it;
//  * any other FileStorage file: a single OpenCV camera.
// `image_size` is passed on for formats that may lack it.
Rig ReadRig(const std::filesystem::path& path, std::optional<ImageSize> image_size = std::nullopt);

// Natural order of names: "cam2" < "cam10" (digit runs compare as numbers).
bool NaturalLess(const std::string& a, const std::string& b);

}  // namespace umbra::camera
