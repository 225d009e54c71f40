#include "engine/common/stop_token.h"

#include <string>

namespace circumplex {

Status StopToken::Check(std::string_view what) const {
  if (cancelled()) return CancelledError(std::string(what) + " cancelled");
  if (deadline_passed()) return DeadlineExceededError(std::string(what) + " deadline passed");
  return Status::Ok();
}

}  // namespace circumplex
