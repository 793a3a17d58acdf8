// `oops options` (commands.hpp).
#include <cstdio>

#include "domains/registry.hpp"
#include "run/commands/commands.hpp"

namespace oops {

int cmd_options(const std::string& domain, bool json) {
  const Domain* d = find_domain(domain);
  if (!d) {
    std::string names;
    for (const auto& known : domains()) names += (names.empty() ? "" : ", ") + known->name();
    throw Error("no domain called '" + domain + "' (" + names + ")");
  }
  const std::vector<OptionInfo> options = d->options();
  if (json) {
    for (const OptionInfo& o : options)
      std::printf(
          "%s\n",
          nlohmann::json(
              {{"name", o.name}, {"kind", o.kind}, {"default", o.default_value}, {"doc", o.doc}})
              .dump()
              .c_str());
    return 0;
  }
  if (options.empty()) {
    std::printf("%s takes no options\n", domain.c_str());
    return 0;
  }
  for (const OptionInfo& o : options) {
    std::printf("%s = %s\n    %s; must be %s\n", o.name.c_str(),
                o.default_value.empty() ? "..." : o.default_value.c_str(), o.doc.c_str(),
                o.kind.c_str());
  }
  return 0;
}

}  // namespace oops
