#include "umbra/util/output_path.h"

#include <system_error>

#include "umbra/util/error.h"

namespace umbra {
namespace fs = std::filesystem;

namespace {
fs::path Normal(const fs::path& p) {
  std::error_code ec;
  fs::path absolute = fs::absolute(p, ec);
  if (ec) absolute = p;
  fs::path canonical = fs::weakly_canonical(absolute, ec);
  if (ec) canonical = absolute.lexically_normal();
  // "dir/" and "dir" are one folder.
  if (!canonical.has_filename() && canonical.has_parent_path()) canonical = canonical.parent_path();
  return canonical;
}
}  // namespace

bool IsSameOrInside(const fs::path& output, const fs::path& input) {
  if (output.empty() || input.empty()) return false;
  std::error_code ec;
  if (fs::exists(output, ec) && fs::exists(input, ec) && fs::equivalent(output, input, ec))
    return true;
  const fs::path out = Normal(output), in = Normal(input);
  auto o = out.begin();
  for (auto i = in.begin(); i != in.end(); ++i, ++o)
    if (o == out.end() || *o != *i) return false;
  return true;
}

void CheckOutputNotInput(const std::string& output_option, const fs::path& output,
                         const std::string& input_option, const fs::path& input) {
  if (!IsSameOrInside(output, input)) return;
  const bool same = Normal(output) == Normal(input);
  throw InputError(output_option, output.string(),
                   same ? "is the same path as " + input_option + " (" + input.string() +
                              "); choose another output so the input is not overwritten"
                        : "lies inside " + input_option + " (" + input.string() +
                              "); choose an output outside it so the input is not overwritten");
}

void CreateOutputFolder(const std::string& option, const fs::path& path) {
  if (path.empty()) return;
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec)
    throw InputError(option, path.string(), "cannot create the output folder: " + ec.message());
  if (!fs::is_directory(path, ec))
    throw InputError(option, path.string(), "exists and is not a folder");
}

}  // namespace umbra
