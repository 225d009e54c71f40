// What a client reads from a failed call's google.rpc details (the
// grpc-status-details-bin trailer), flattened for assertions.
#ifndef CIRCUMPLEX_TESTS_SUPPORT_ERROR_DETAILS_H_
#define CIRCUMPLEX_TESTS_SUPPORT_ERROR_DETAILS_H_

#include <string>
#include <utility>
#include <vector>

#include <grpcpp/support/error_details.h>
#include <grpcpp/support/status.h>

#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"

namespace circumplex::testing {

struct ErrorDetails {
  bool present = false;  // the trailer held a google.rpc.Status
  int code = -1;         // its code (must equal the call's)
  std::string reason, domain;
  int error_infos = 0;                // how many ErrorInfo (exactly one expected)
  std::vector<std::string> fields;    // BadRequest field violations
  double retry_delay_s = -1;          // RetryInfo; -1 when absent
  std::vector<std::string> subjects;  // PreconditionFailure subjects
  std::vector<std::string> subject_types;
};

inline ErrorDetails DecodeErrorDetails(const grpc::Status& status) {
  ErrorDetails out;
  google::rpc::Status details;
  if (status.error_details().empty() || !grpc::ExtractErrorDetails(status, &details).ok()) {
    return out;
  }
  out.present = true;
  out.code = details.code();
  for (const google::protobuf::Any& any : details.details()) {
    google::rpc::ErrorInfo info;
    google::rpc::BadRequest bad;
    google::rpc::RetryInfo retry;
    google::rpc::PreconditionFailure failure;
    if (any.UnpackTo(&info)) {
      ++out.error_infos;
      out.reason = info.reason();
      out.domain = info.domain();
    } else if (any.UnpackTo(&bad)) {
      for (const auto& v : bad.field_violations()) out.fields.push_back(v.field());
    } else if (any.UnpackTo(&retry)) {
      out.retry_delay_s = retry.retry_delay().seconds() + retry.retry_delay().nanos() * 1e-9;
    } else if (any.UnpackTo(&failure)) {
      for (const auto& v : failure.violations()) {
        out.subjects.push_back(v.subject());
        out.subject_types.push_back(v.type());
      }
    }
  }
  return out;
}

}  // namespace circumplex::testing

#endif  // CIRCUMPLEX_TESTS_SUPPORT_ERROR_DETAILS_H_
