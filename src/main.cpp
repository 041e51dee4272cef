#include <csignal>

#include "app/cli.h"

int main(int argc, char** argv) {
  // A reader of stderr that goes away (`illum render ... 2>&1 | head -1`) must not kill the
  // render: writes to the closed pipe fail with EPIPE instead, and progress output ignores it.
  std::signal(SIGPIPE, SIG_IGN);
  return illum::runCli(argc, argv);
}
