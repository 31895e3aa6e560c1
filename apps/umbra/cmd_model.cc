// umbra model info | learn-shape
#include <spdlog/spdlog.h>

#include <iostream>

#include "cli.h"
#include "umbra/body/body_model.h"
#include "umbra/body/kinematics.h"
#include "umbra/body/model_summary.h"
#include "umbra/body/pose.h"
#include "umbra/body/shape_space.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {
namespace {

// "table" (Table 3.3 lengths, template surface), "male" / "female" (the ANSUR II means).
body::Shape ShapeByName(const std::string& name) {
  if (name == "table") return body::Shape::MeanMale();
  if (name == "male" || name == "female") return body::ShapeSpace::Builtin(name).MeanShape();
  throw InputError("--shape", "", "unknown shape '" + name + "'; expected table, male or female");
}

}  // namespace

Runner AddModelCommands(CLI::App& app, GlobalOptions& global) {
  CLI::App* model = app.add_subcommand("model", "Inspect the human model and its shape spaces");
  model->require_subcommand(1);

  struct InfoArgs {
    std::string shape = "table";
  };
  auto info_args = std::make_shared<InfoArgs>();
  CLI::App* info = model->add_subcommand(
      "info", "Print the model: parts, parameter sets, stature, surface size");
  info->add_option("--shape", info_args->shape,
                   "table (thesis Table 3.3), male or female (ANSUR II means)")
      ->capture_default_str();
  info->add_flag("--json", global.json, "Print a JSON document");
  info->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  struct LearnArgs {
    std::string ansur;
    std::string out = "data/shape";
  };
  auto learn_args = std::make_shared<LearnArgs>();
  CLI::App* learn = model->add_subcommand(
      "learn-shape", "Learn the PCA shape spaces (Eq. 3.17-3.21) from ANSUR II and write them");
  learn
      ->add_option("--ansur", learn_args->ansur,
                   "Folder with ansur2_male.csv and ansur2_female.csv")
      ->required();
  learn->add_option("--out", learn_args->out, "Output folder")->capture_default_str();
  learn->add_flag("--json", global.json, "Print a JSON summary (the files written)");
  learn->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  return [=, &global]() -> int {
    if (info->parsed()) {
      const body::BodyModel m(ShapeByName(info_args->shape));
      const body::ModelSummary summary = body::SummarizeModel(m, info_args->shape);
      if (global.json) {
        PrintJson(body::ToJson(summary));
        return 0;
      }
      if (global.quiet) return 0;
      std::string sets;
      for (const auto& set : summary.parameter_sets) {
        if (!sets.empty()) sets += ", ";
        sets += set.name + " " + std::to_string(set.size);
        if (set.free != set.size) sets += " (" + std::to_string(set.free) + " free)";
      }
      std::cout << "umbra human model (RAMSIS-style, thesis chapter 3), shape '" << summary.shape
                << "'\n"
                << "  body parts      " << summary.parts << " (+" << summary.end_points
                << " end points)\n"
                << "  parameter sets  " << sets << "\n"
                << "  stature         " << static_cast<int>(summary.stature_mm + 0.5)
                << " mm (null pose)\n"
                << "  surface         " << summary.slices << " slices, " << summary.vertices
                << " vertices, " << summary.triangles << " triangles\n";
      return 0;
    }
    if (learn->parsed()) {
      CheckOutputNotInput("--out", learn_args->out, "--ansur", learn_args->ansur);
      body::RegenerateShapeSpaces(learn_args->ansur, learn_args->out);
      if (global.json)
        PrintJson({{"male", learn_args->out + "/ansur2_male.json"},
                   {"female", learn_args->out + "/ansur2_female.json"}});
      else if (!global.quiet)
        std::cout << "wrote " << learn_args->out << "/ansur2_male.json and ansur2_female.json\n";
      return 0;
    }
    return -1;
  };
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump() << std::endl; }

}  // namespace umbra::cli
