// Bad input to the calibration readers: each case must throw umbra::InputError naming the file
// and the offending key (or line), never crash or throw anything else.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <sstream>
#include <utility>

#include "umbra/camera/calibration_io.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::camera::calibration_io_badarg_test {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using umbra::testing::ScratchDir;
using umbra::testing::SharedData;

constexpr ImageSize kSize{644, 486};

using umbra::testing::InputErrorOf;

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// config.xml of cam1 with the element `<key ...>...</key>` replaced by `replacement`.
std::string Cam1ConfigWith(const std::string& key, const std::string& replacement) {
  std::string xml = ReadText(SharedData("real/uu-seated/cam1/config.xml"));
  const size_t begin = xml.find("<" + key);
  const std::string close = "</" + key + ">";
  const size_t end = xml.find(close);
  if (begin == std::string::npos || end == std::string::npos) return xml;
  return xml.replace(begin, end + close.size() - begin, replacement);
}

constexpr char kCam1[] = "real/uu-seated/cam1/config.xml";

TEST(CalibrationBadInput, MissingFile) {
  const fs::path path = ScratchDir("camera_bad_missing") / "no_such_config.xml";
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(path, kSize); }),
              AllOf(HasSubstr("no_such_config.xml"), HasSubstr("not found")));
  EXPECT_THAT(InputErrorOf([&] { ReadPose2Sim(path.parent_path() / "Calib.toml"); }),
              HasSubstr("Calib.toml"));
  EXPECT_THAT(InputErrorOf([&] { ReadRig(path.parent_path() / "nothing_here"); }),
              HasSubstr("nothing_here"));
}

TEST(CalibrationBadInput, RandomTextIsNotACalibration) {
  const fs::path dir = ScratchDir("camera_bad_random");
  const std::string junk = "The quick brown fox\n  jumps: [over\n<the> lazy dog }}\n%%%\n";
  for (const char* name : {"junk.xml", "junk.yml", "junk.json"}) {
    WriteText(dir / name, junk);
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / name, kSize); }), HasSubstr(name));
    EXPECT_THAT(InputErrorOf([&] { ReadRig(dir / name, kSize); }), HasSubstr(name));
  }
  WriteText(dir / "junk.toml", junk);
  EXPECT_THAT(InputErrorOf([&] { ReadPose2Sim(dir / "junk.toml"); }),
              AllOf(HasSubstr("junk.toml"), HasSubstr("line")));
  // Valid XML, but not a calibration.
  WriteText(dir / "other.xml",
            "<?xml version=\"1.0\"?>\n<opencv_storage>\n<a>1</a>\n"
            "</opencv_storage>\n");
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "other.xml", kSize); }),
              AllOf(HasSubstr("other.xml"), HasSubstr("camera_matrix")));
}

TEST(CalibrationBadInput, BinaryBytesAreRefusedBeforeOpenCvParsesThem) {
  // A NUL byte: OpenCV reads the text as C strings, so the file would end early.
  const fs::path dir = ScratchDir("camera_bad_nul");
  const std::string crash("\0<?xml version=\0", 17);
  for (const char* name : {"nul.xml", "nul.yml", "nul.json"}) {
    { std::ofstream(dir / name, std::ios::binary) << crash; }
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / name, kSize); }),
                AllOf(HasSubstr(name), HasSubstr("byte 0"), HasSubstr("NUL byte")));
    EXPECT_THAT(InputErrorOf([&] { ReadRig(dir / name, kSize); }), HasSubstr("NUL byte"));
  }
  // Found by fuzzing as well: a file ending right after an attribute's '=' (blanks after it
  // too) made OpenCV's XML parser read through a null pointer.
  for (const std::string& text : {std::string("<?xml version="),
                                  std::string("<?xml version=\"1.0\"?><opencv_storage><a b= \n")}) {
    { std::ofstream(dir / "eq.xml", std::ios::binary) << text; }
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "eq.xml", kSize); }),
                AllOf(HasSubstr("eq.xml"), HasSubstr("ends after '='")));
  }
  // Found by fuzzing: OpenCV's YAML parser asked std::string for an impossible length on this
  // (a std::length_error, not a cv::Exception, escaped the reader). Its top level is indented,
  // which is now refused before OpenCV parses it.
  { std::ofstream(dir / "length.yml", std::ios::binary) << "%YAML:1.\n  d:%\n  :"; }
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "length.yml", kSize); }),
              AllOf(HasSubstr("length.yml"), HasSubstr("line 2"), HasSubstr("indented")));
  // A NUL after a valid start is refused the same way, naming where it is.
  {
    std::ofstream(dir / "late.xml", std::ios::binary)
        << std::string("<?xml version=\"1.0\"?>\0", 22);
  }
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "late.xml", kSize); }),
              HasSubstr("byte 21"));
}

// OpenCV 4.6's YAML parser never returns on these (the first was found by fuzzing): the top level
// of the document ends before the file does and a '-' follows. Each is refused first, naming the
// line; a test that regressed would hang here rather than fail.
TEST(CalibrationBadInput, YamlOnWhichOpenCvWouldLoopIsRefusedFirst) {
  const fs::path dir = ScratchDir("camera_bad_yaml_loop");
  struct Case {
    const char* text;
    const char* line;
    const char* words;
  };
  for (const Case& c : {
           Case{"%YAML:1.0\n---\n  d:x\n0\"\n  - \"\n", "line 3", "indented"},
           Case{"%YAML:1.0\n[1, 2]\n- x\n", "line 2", "not a mapping of keys"},
           Case{"%YAML:1.0\n---\na: 1\n...\n- x\n", "line 5", "after the end of the YAML document"},
           Case{"%YAML:1.0\n---  a: 1\n- x\n", "line 2", "document-start line"},
       }) {
    WriteText(dir / "loop.yml", c.text);
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "loop.yml", kSize); }),
                AllOf(HasSubstr("loop.yml"), HasSubstr(c.line), HasSubstr(c.words)))
        << c.text;
    EXPECT_THAT(InputErrorOf([&] { ReadRig(dir / "loop.yml", kSize); }), HasSubstr(c.words));
  }
  // Blank lines, comments and a '...' with only comments after it are fine: this one is read
  // up to the missing camera matrix.
  WriteText(dir / "ok.yml", "%YAML:1.0\n# comment\n---\n\nimage_width: 640\n...\n# end\n");
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "ok.yml", kSize); }),
              HasSubstr("camera_matrix"));
}

// OpenCV's readers recurse once per level of nesting, without a limit: a deep file overflows
// the stack, a crash no exception catches. Calibration files nest three levels.
TEST(CalibrationBadInput, DeepNestingIsRefusedBeforeOpenCvRecursesIntoIt) {
  const fs::path dir = ScratchDir("camera_bad_nesting");
  constexpr int kLevels = 200000;
  std::string yaml = "%YAML:1.0\na: ", xml = "<?xml version=\"1.0\"?>\n", json = "{\"a\": ";
  for (int i = 0; i < kLevels; ++i) {
    yaml += '[';
    xml += "<a>";
    json += "{\"a\": ";
  }
  for (const auto& [name, text] :
       {std::pair{"deep.yml", yaml}, std::pair{"deep.xml", xml}, std::pair{"deep.json", json}}) {
    WriteText(dir / name, text);
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / name, kSize); }),
                AllOf(HasSubstr(name), HasSubstr("nests 2000"), HasSubstr("levels deep")));
  }
  // Brackets inside quoted strings do not count.
  WriteText(dir / "quoted.yml", "%YAML:1.0\nname: \"" + std::string(100, '[') + "\"\n");
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "quoted.yml", kSize); }),
              HasSubstr("camera_matrix"));
}

TEST(CalibrationBadInput, MissingKey) {
  UMBRA_REQUIRE_FILE(SharedData(kCam1));
  const fs::path dir = ScratchDir("camera_bad_missing_key");
  for (const char* key : {"distortion_coefficients", "rotation_vectors", "translation_vectors"}) {
    const fs::path path = dir / (std::string("no_") + key + ".xml");
    WriteText(path, Cam1ConfigWith(key, ""));
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(path, kSize); }),
                AllOf(HasSubstr(path.filename().string()), HasSubstr("key " + std::string(key)),
                      HasSubstr("missing")));
  }
  // The alternative spelling names its own key.
  const fs::path alt_src = SharedData("real/uu-seated/cam1/config_alt.xml");
  std::string alt = ReadText(alt_src);
  alt.erase(alt.find("<Translation"), alt.find("</Translation>") + 14 - alt.find("<Translation"));
  WriteText(dir / "alt.xml", alt);
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "alt.xml", kSize); }),
              AllOf(HasSubstr("alt.xml"), HasSubstr("key Translation")));
}

TEST(CalibrationBadInput, MissingImageSize) {
  UMBRA_REQUIRE_FILE(SharedData(kCam1));
  const fs::path dir = ScratchDir("camera_bad_size");
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(SharedData(kCam1)); }),
              AllOf(HasSubstr("config.xml"), HasSubstr("image_width")));
  // A file with a size that contradicts the caller's.
  WriteText(dir / "sized.xml",
            Cam1ConfigWith("camera_matrix",
                           "<image_width>640</image_width>"
                           "<image_height>480</image_height>"
                           "<camera_matrix type_id=\"opencv-matrix\"><rows>3</rows>"
                           "<cols>3</cols><dt>d</dt><data>492 0 341 0 494 225 0 0 1"
                           "</data></camera_matrix>"));
  EXPECT_NO_THROW(ReadOpenCvCalibration(dir / "sized.xml"));
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "sized.xml", kSize); }),
              AllOf(HasSubstr("sized.xml"), HasSubstr("image_width"), HasSubstr("640x480")));
}

TEST(CalibrationBadInput, WrongMatrixSize) {
  UMBRA_REQUIRE_FILE(SharedData(kCam1));
  const fs::path dir = ScratchDir("camera_bad_shape");
  WriteText(dir / "k23.xml",
            Cam1ConfigWith("camera_matrix",
                           "<camera_matrix type_id=\"opencv-matrix\"><rows>2</rows>"
                           "<cols>3</cols><dt>d</dt><data>492 0 341 0 494 225"
                           "</data></camera_matrix>"));
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "k23.xml", kSize); }),
              AllOf(HasSubstr("k23.xml"), HasSubstr("key camera_matrix"), HasSubstr("3x3"),
                    HasSubstr("2x3")));
  // rows x cols that do not match the data.
  WriteText(dir / "short.xml",
            Cam1ConfigWith("translation_vectors",
                           "<translation_vectors type_id=\"opencv-matrix\"><rows>3</rows>"
                           "<cols>1</cols><dt>d</dt><data>1 2</data></translation_vectors>"));
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "short.xml", kSize); }),
              AllOf(HasSubstr("short.xml"), HasSubstr("key translation_vectors")));
  // A header claiming 10^10 elements, or cols that are no number: refused before OpenCV
  // allocates the matrix (found by fuzzing).
  WriteText(
      dir / "huge.xml",
      Cam1ConfigWith("translation_vectors",
                     "<translation_vectors type_id=\"opencv-matrix\"><rows>100000</rows>"
                     "<cols>100000</cols><dt>d</dt><data>1 2 3</data></translation_vectors>"));
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "huge.xml", kSize); }),
              AllOf(HasSubstr("huge.xml"), HasSubstr("key translation_vectors"),
                    HasSubstr("at most 64 elements")));
  WriteText(dir / "cols.xml",
            Cam1ConfigWith("translation_vectors",
                           "<translation_vectors type_id=\"opencv-matrix\"><rows>3</rows>"
                           "<cols>x</cols><dt>d</dt><data>1 2 3</data></translation_vectors>"));
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "cols.xml", kSize); }),
              AllOf(HasSubstr("cols.xml"), HasSubstr("whole numbers")));
  // Six distortion coefficients is no OpenCV model.
  WriteText(dir / "d6.xml",
            Cam1ConfigWith("distortion_coefficients",
                           "<distortion_coefficients type_id=\"opencv-matrix\"><rows>1</rows>"
                           "<cols>6</cols><dt>d</dt><data>0 0 0 0 0 0</data>"
                           "</distortion_coefficients>"));
  EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(dir / "d6.xml", kSize); }),
              AllOf(HasSubstr("d6.xml"), HasSubstr("key distortion_coefficients")));
  // Eight, with a rational term this model does not have.
  WriteText(dir / "d8.xml",
            Cam1ConfigWith("distortion_coefficients",
                           "<distortion_coefficients type_id=\"opencv-matrix\"><rows>1</rows>"
                           "<cols>8</cols><dt>d</dt><data>0 0 0 0 0 0.5 0 0</data>"
                           "</distortion_coefficients>"));
  EXPECT_THAT(
      InputErrorOf([&] { ReadOpenCvCalibration(dir / "d8.xml", kSize); }),
      AllOf(HasSubstr("d8.xml"), HasSubstr("key distortion_coefficients"), HasSubstr("not zero")));
}

TEST(CalibrationBadInput, NonPositiveFocalLength) {
  UMBRA_REQUIRE_FILE(SharedData(kCam1));
  const fs::path dir = ScratchDir("camera_bad_focal");
  for (const char* fx : {"-492", "0"}) {
    const fs::path path = dir / (std::string("fx") + fx + ".xml");
    WriteText(path, Cam1ConfigWith("camera_matrix",
                                   std::string("<camera_matrix type_id=\"opencv-matrix\">"
                                               "<rows>3</rows><cols>3</cols><dt>d</dt><data>") +
                                       fx + " 0 341 0 494 225 0 0 1</data></camera_matrix>"));
    EXPECT_THAT(InputErrorOf([&] { ReadOpenCvCalibration(path, kSize); }),
                AllOf(HasSubstr(path.filename().string()), HasSubstr("key camera_matrix"),
                      HasSubstr("positive")));
  }
  WriteText(dir / "Calib.toml",
            "[cam_01]\nname = \"a\"\nsize = [640, 480]\n"
            "matrix = [[0.0, 0, 320], [0, 500, 240], [0, 0, 1]]\n"
            "distortions = [0, 0, 0, 0]\nrotation = [0, 0, 0]\ntranslation = [0, 0, 1]\n");
  EXPECT_THAT(
      InputErrorOf([&] { ReadPose2Sim(dir / "Calib.toml"); }),
      AllOf(HasSubstr("Calib.toml"), HasSubstr("key cam_01.matrix"), HasSubstr("positive")));
}

constexpr char kGoodToml[] =
    "[cam_01]\nname = \"a\"\nsize = [640, 480]\n"
    "matrix = [[500.0, 0.0, 320.0], [0.0, 500.0, 240.0], [0.0, 0.0, 1.0]]\n"
    "distortions = [0.0, 0.0, 0.0, 0.0]\nrotation = [0.0, 0.0, 0.0]\n"
    "translation = [0.0, 0.0, 1.0]\nfisheye = false\n\n[metadata]\nadjusted = false\n";

std::string TomlWith(const std::string& from, const std::string& to) {
  std::string s = kGoodToml;
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST(CalibrationBadInput, Pose2SimBadValues) {
  const fs::path dir = ScratchDir("camera_bad_toml");
  WriteText(dir / "good.toml", kGoodToml);
  EXPECT_NO_THROW(ReadPose2Sim(dir / "good.toml"));

  struct Case {
    std::string from, to, key, what;
  };
  const std::vector<Case> cases = {
      {"[0.0, 500.0, 240.0]", "[0.0, \"five hundred\", 240.0]", "key cam_01.matrix[1][1]",
       "expected a number"},
      {"[0.0, 500.0, 240.0]", "[0.0, 500.0]", "key cam_01.matrix[1]", "3 numbers"},
      {"rotation = [0.0, 0.0, 0.0]", "rotation = \"none\"", "key cam_01.rotation", "Rodrigues"},
      {"translation = [0.0, 0.0, 1.0]\n", "", "key cam_01.translation", "missing"},
      {"size = [640, 480]", "size = [640.5, 480]", "key cam_01.size", "whole numbers"},
      {"fisheye = false", "fisheye = true", "key cam_01.fisheye", "fisheye"},
      {"distortions = [0.0, 0.0, 0.0, 0.0]", "distortions = [0.0, 0.0]", "key cam_01.distortions",
       "got 2 entries"},
      {"rotation = [0.0, 0.0, 0.0]", "rotation = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.1]]",
       "key cam_01.rotation", "moving cameras"},
  };
  for (size_t i = 0; i < cases.size(); ++i) {
    const fs::path path = dir / ("bad" + std::to_string(i) + ".toml");
    WriteText(path, TomlWith(cases[i].from, cases[i].to));
    EXPECT_THAT(InputErrorOf([&] { ReadPose2Sim(path); }),
                AllOf(HasSubstr(path.filename().string()), HasSubstr(cases[i].key),
                      HasSubstr(cases[i].what)));
  }
  // Broken syntax: the line is named.
  WriteText(dir / "syntax.toml", "[cam_01]\nname = \"a\"\nsize = [640, 480\n");
  EXPECT_THAT(InputErrorOf([&] { ReadPose2Sim(dir / "syntax.toml"); }),
              AllOf(HasSubstr("syntax.toml"), HasSubstr("line")));
  // Only metadata.
  WriteText(dir / "empty.toml", "[metadata]\nadjusted = false\n");
  EXPECT_THAT(InputErrorOf([&] { ReadPose2Sim(dir / "empty.toml"); }),
              AllOf(HasSubstr("empty.toml"), HasSubstr("no camera")));
}

TEST(CalibrationBadInput, EasyMocapMissingAndBadKeys) {
  const fs::path dir = ScratchDir("camera_bad_easymocap");
  Rig rig;
  rig.Add(Camera::LookAt("c1", 640, 480, 500, {0, -3000, 1000}, {0, 0, 1000}, {0, 0, 1}));
  WriteEasyMocap(dir / "intri.yml", dir / "extri.yml", rig);
  const std::string intri = ReadText(dir / "intri.yml");
  const std::string extri = ReadText(dir / "extri.yml");

  // extri without T_c1.
  std::string no_t = extri;
  no_t.erase(no_t.find("T_c1:"));
  WriteText(dir / "extri_no_t.yml", no_t);
  EXPECT_THAT(InputErrorOf([&] { ReadEasyMocap(dir / "intri.yml", dir / "extri_no_t.yml"); }),
              AllOf(HasSubstr("extri_no_t.yml"), HasSubstr("key T_c1"), HasSubstr("missing")));

  // intri listing a camera that has no K_.
  std::string extra = intri;
  extra.replace(extra.find("- c1"), 4, "- c1\n   - c9");
  WriteText(dir / "intri_extra.yml", extra);
  EXPECT_THAT(InputErrorOf([&] { ReadEasyMocap(dir / "intri_extra.yml", dir / "extri.yml"); }),
              AllOf(HasSubstr("intri_extra.yml"), HasSubstr("key K_c9")));

  // No names at all.
  WriteText(dir / "intri_nonames.yml", "%YAML:1.0\n---\nfoo: 1\n");
  EXPECT_THAT(InputErrorOf([&] { ReadEasyMocap(dir / "intri_nonames.yml", dir / "extri.yml"); }),
              AllOf(HasSubstr("intri_nonames.yml"), HasSubstr("key names")));

  // A camera name that cannot be a FileStorage key.
  Rig bad;
  bad.Add(Camera::LookAt("cam 1.left", 640, 480, 500, {0, -3000, 0}, {0, 0, 0}, {0, 0, 1}));
  EXPECT_THAT(InputErrorOf([&] { WriteEasyMocap(dir / "i2.yml", dir / "e2.yml", bad); }),
              AllOf(HasSubstr("i2.yml"), HasSubstr("cam 1.left")));
}

TEST(CalibrationBadInput, UnknownCameraInSubset) {
  Rig rig;
  for (const char* n : {"cam1", "cam2"}) {
    rig.Add(Camera::LookAt(n, 640, 480, 500, {0, -3000, 0}, {0, 0, 0}, {0, 0, 1}));
  }
  EXPECT_THAT(InputErrorOf([&] {
                rig.Subset({"cam2", "cam7"}, "--cameras");
              }),
              AllOf(HasSubstr("--cameras"), HasSubstr("cam7"), HasSubstr("cam1, cam2")));
  EXPECT_THAT(InputErrorOf([&] { rig.Get("camX", "session.toml"); }),
              AllOf(HasSubstr("session.toml"), HasSubstr("camX")));
}

TEST(CalibrationBadInput, UnwritableOrUnknownPaths) {
  const fs::path dir = ScratchDir("camera_bad_write");
  const Camera cam = Camera::LookAt("c", 640, 480, 500, {0, -3000, 0}, {0, 0, 0}, {0, 0, 1});
  EXPECT_THAT(InputErrorOf([&] { WriteOpenCvCalibration(dir / "missing_dir" / "c.xml", cam); }),
              HasSubstr("c.xml"));
  EXPECT_THAT(InputErrorOf([&] { WriteOpenCvCalibration(dir / "c.txt", cam); }),
              AllOf(HasSubstr("c.txt"), HasSubstr("extension")));
  EXPECT_THAT(InputErrorOf([&] { WritePose2Sim(dir / "missing_dir" / "Calib.toml", Rig({cam})); }),
              HasSubstr("Calib.toml"));
  WriteText(dir / "calib.csv", "1,2,3\n");
  EXPECT_THAT(InputErrorOf([&] { ReadRig(dir / "calib.csv"); }),
              AllOf(HasSubstr("calib.csv"), HasSubstr("unknown calibration format")));
  EXPECT_THAT(InputErrorOf([&] { ReadRig(dir); }), HasSubstr("no calibration found"));
}

}  // namespace
}  // namespace umbra::camera::calibration_io_badarg_test
