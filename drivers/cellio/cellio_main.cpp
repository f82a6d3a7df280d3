// cellio: device console for the FlexCast workcell (printer, dispenser, tilt table).
#include <iostream>

#include "drivers/cellio/cellio.h"

int main(int argc, char** argv) {
  return flexcast::drivers::run_cellio(argc, argv, std::cout, std::cerr);
}
