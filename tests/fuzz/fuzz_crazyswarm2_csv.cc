// libFuzzer entry point: FuzzCrazyswarm2Csv (tests/fuzz/export_fuzz_targets.h).
#include "tests/fuzz/export_fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  swan::export_::fuzz::FuzzCrazyswarm2Csv({data, size});
  return 0;
}
