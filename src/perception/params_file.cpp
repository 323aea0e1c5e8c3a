#include "iropro/perception/params_file.h"

#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace iropro {
namespace perception {

bool loadTabletopParamsFile(const std::string& path, TabletopParams& params, std::string* error) {
  auto fail = [&](int line, const std::string& what) {
    if (error) {
      std::ostringstream os;
      os << path;
      if (line > 0) os << ":" << line;
      os << ": " << what;
      *error = os.str();
    }
    return false;
  };
  std::ifstream in(path);
  if (!in) return fail(0, "cannot open the file");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::Exception& e) {
    return fail(e.mark.line + 1, std::string("not valid YAML: ") + e.msg);
  }
  if (root.IsNull()) return true;  // an empty file changes nothing
  if (!root.IsMap()) return fail(root.Mark().line + 1, "expected name: value pairs");
  TabletopParams updated = params;
  for (const auto& kv : root) {
    const int line = kv.first.Mark().line + 1;
    if (!kv.first.IsScalar()) return fail(line, "expected a parameter name");
    const std::string name = kv.first.as<std::string>();
    if (!kv.second.IsScalar()) return fail(line, name + ": expected a single value");
    std::string message;
    if (!setTabletopParam(updated, name, kv.second.as<std::string>(), &message)) return fail(line, message);
  }
  std::string message;
  if (!validateTabletopParams(updated, &message)) return fail(0, message);
  params = updated;
  return true;
}

}  // namespace perception
}  // namespace iropro
