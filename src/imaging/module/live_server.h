// The module's HTTP entry points (imaging_api.h, live_server.cpp).
#pragma once

#include <string>

#include "imaging/imaging_api.h"

namespace illum {

LiveServer* startLiveServer(const std::string& host, int port, const LiveServerHandlers& handlers,
                            std::string* error);
int liveServerPort(const LiveServer* server);
void stopLiveServer(LiveServer* server);

}  // namespace illum
