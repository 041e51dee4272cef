#include "app/cli.h"

int main(int argc, char** argv) { return illum::runCli(argc, argv); }
