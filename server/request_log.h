// Logs at the server's edge: one line per request, and startup/shutdown
// lines, in text or JSON (one object per line, for log collectors).
//
// Every line goes through LogEvent so the JSON format is always valid JSON:
// fields are escaped by nlohmann::json, never pasted into a pattern. Text
// lines read "<event> key=value key=value ..." with strings quoted when they
// hold spaces. The engine never logs; reactors build a RequestRecord while
// the call runs and log it once, from OnDone, when the final status is known.
#ifndef CIRCUMPLEX_SERVER_REQUEST_LOG_H_
#define CIRCUMPLEX_SERVER_REQUEST_LOG_H_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <grpcpp/support/status.h>
#include <spdlog/common.h>
#include <nlohmann/json.hpp>

#include "engine/common/status.h"
#include "wire/grpc_code_names.h"  // GrpcCodeName, for the status field

namespace circumplex::server {

enum class LogFormat { kText, kJson };

// "text" or "json".
bool ParseLogFormat(std::string_view name, LogFormat* format);

// Installs the default logger: stderr, the given format, and a level among
// trace, debug, info, warn, error, critical, off.
Status ConfigureLogging(LogFormat format, std::string_view level);

// One log line: `event` ("request", "startup", ...) plus ordered fields.
// `fields` must be a JSON object.
void LogEvent(spdlog::level::level_enum level, std::string_view event,
              const nlohmann::ordered_json& fields);
// The line LogEvent would write, without the time and level prefix.
std::string FormatEvent(LogFormat format, std::string_view event,
                        const nlohmann::ordered_json& fields);

struct RequestRecord {
  std::string id;      // request_id.h: also sent back as trailing metadata
  std::string peer;    // "ipv4:127.0.0.1:53412"
  std::string method;  // "AnalyzeEmotion", ...
  std::string clip_id;
  int frames_in = 0;   // frames received
  int frames_out = 0;  // frames sent (Stylize)
  grpc::StatusCode code = grpc::StatusCode::OK;
  std::string message;     // the status message sent, when not OK
  std::string reason;      // its ErrorInfo reason ("QUEUE_FULL"), when not OK
  double queue_ms = 0;     // waiting for a worker
  double duration_ms = 0;  // from the call's start to its status
  // (stage, seconds) for the metrics: "queue", "analysis", Stylize's stages.
  std::vector<std::pair<std::string, double>> stages;
};

nlohmann::ordered_json RequestFields(const RequestRecord& record);
// Info for OK, warn for server-side failures (RESOURCE_EXHAUSTED,
// INTERNAL, ...), info for client-caused ones (INVALID_ARGUMENT, CANCELLED).
void LogRequest(const RequestRecord& record);

}  // namespace circumplex::server

#endif  // CIRCUMPLEX_SERVER_REQUEST_LOG_H_
