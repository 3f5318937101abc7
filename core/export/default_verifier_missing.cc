#include "core/export/export.h"

namespace swan::export_ {

Verifier DefaultVerifier() {
  Verifier verifier;
  verifier.show = [](const Show&, const Progress&) -> Expected<SafetyCertificate> {
    return MakeError(ErrorCode::kUnavailable,
                     "this build has no safety verifier (core/safety/verify); exports fail closed");
  };
  return verifier;
}

}  // namespace swan::export_
