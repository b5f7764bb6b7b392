// libFuzzer harness of the configuration parser (what `sphdrop run CONFIG.json --set k=v` and
// the service read): bytes as a JSON document through config::validate, normalise and
// RunConfig::from_json, or, when they are not JSON, as a --set assignment on the defaults.
// Invariants: a document validate() accepts is accepted by from_json and normalise is
// idempotent; every problem has a JSON pointer; only ConfigError is ever thrown.
#include "core/config/run_config.h"
#include "core/config/schema.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

using sphdrop::RunConfig;
using nlohmann::json;
namespace config = sphdrop::config;

[[noreturn]] void broken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "invariant broken: %s: %s\n", what, detail.c_str());
  std::abort();
}

void check_document(const json& doc) {
  const auto problems = config::validate(doc);
  for (const auto& p : problems)
    if (!(p.pointer.empty() || p.pointer[0] == '/')) broken("a problem without a JSON pointer", p.pointer);
  if (!problems.empty()) {
    try {
      RunConfig::from_json(doc);
    } catch (const config::ConfigError&) {
      return;  // refused as validate said
    }
    broken("from_json accepted what validate refused", problems.front().pointer);
  }
  const json once = config::normalise(doc);
  if (config::normalise(once) != once) broken("normalise is not idempotent", once.dump());
  const RunConfig run = RunConfig::from_json(doc);  // must not throw
  if (run.normalised != once) broken("from_json normalised differently", doc.dump());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const json doc = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_discarded()) {
    check_document(doc);
    return 0;
  }
  json d = config::defaults();
  try {
    config::apply_override(d, text.substr(0, text.find('\n')));
  } catch (const config::ConfigError&) {
    return 0;
  }
  check_document(d);
  return 0;
}
