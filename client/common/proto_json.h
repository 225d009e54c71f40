// A proto message as the command-line tools print --json: Protobuf's JSON
// mapping with the proto field names (snake_case, as in stylizer.proto) and
// zero values included, so a field is never missing just because it is 0.
// `circumplex` prints the server's replies this way and circumplex-offline
// the same messages filled by the same conversions (wire/clip_codec.h), so
// a script reads both tools' output alike.
#ifndef CIRCUMPLEX_CLIENT_COMMON_PROTO_JSON_H_
#define CIRCUMPLEX_CLIENT_COMMON_PROTO_JSON_H_

#include <string>

#include <google/protobuf/message.h>

namespace circumplex::client {

// Indented JSON of `message` ("{}" if it cannot be printed).
std::string ToJson(const google::protobuf::Message& message);

}  // namespace circumplex::client

#endif  // CIRCUMPLEX_CLIENT_COMMON_PROTO_JSON_H_
