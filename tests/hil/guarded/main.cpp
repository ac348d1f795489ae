// marvel-guarded: the marvel firmware with the allocation guard armed over its acquisition loop.
// Same command line as marvel; prints the guard's summary line last and exits 4 when the loop
// allocated (or the firmware's own status when that is not 0).
#include <cstdio>
#include <iostream>

#include "firmware_cli.hpp"
#include "loop_guard.hpp"

int main(int argc, char** argv) {
  marvel::hil::LoopAllocationGuard guard;
  guard.install();
  const int status = marvel::firmware::run(argc, argv, std::cout, std::cerr);
  guard.uninstall();
  std::cout << guard.summary() << std::endl;
  const bool violated = guard.loops() > 0 && !guard.clean();
  if (status != 0) return status;
  return violated ? 4 : 0;
}
