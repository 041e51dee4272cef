#include <csignal>

#include "app/cli.h"
#include "core/temp_files.h"

int main(int argc, char** argv) {
  // A reader of stderr that goes away (`illum render ... 2>&1 | head -1`) must not kill the
  // render: writes to the closed pipe fail with EPIPE instead, and progress output ignores it.
  std::signal(SIGPIPE, SIG_IGN);
  // SIGINT, SIGTERM, SIGHUP and SIGQUIT never leave a half-written temporary file behind.
  illum::installTemporaryFileCleanup();
  return illum::runCli(argc, argv);
}
