// The pages' script and style sheet (server/static/), compiled into the executable so that
// the service needs no files beside it. Served at /static/sphdrop.js and /static/sphdrop.css.
#pragma once

#include <string_view>

namespace sphdrop::server::assets {

extern const std::string_view kScript;      // server/static/sphdrop.js
extern const std::string_view kStyleSheet;  // server/static/sphdrop.css

}  // namespace sphdrop::server::assets
