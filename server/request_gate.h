// Request gating: what is refused before a handler runs (and, for bodies, before they are read):
// chunked or compressed request bodies, a Content-Length above the body limit, and requests
// without a valid bearer token when tokens are configured (routes marked open excepted).
#pragma once

#include "server/api_context.h"

#include <httplib.h>

namespace sphdrop::server {

/// The pre-routing handler: Handled after answering a refusal, Unhandled to go on routing.
httplib::Server::HandlerResponse gate_request(const ApiContext& ctx, const httplib::Request& req,
                                              httplib::Response& res);

}  // namespace sphdrop::server
