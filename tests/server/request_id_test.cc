#include "server/request_id.h"

#include <gtest/gtest.h>

#include <map>
#include <set>
#include <string>
#include <vector>

namespace circumplex::server {
namespace {

using Metadata = std::multimap<grpc::string_ref, grpc::string_ref>;

TEST(RequestId, TheClientsXRequestIdWhenItIsAToken) {
  EXPECT_EQ(RequestIdFor(Metadata{{"x-request-id", "job-42.frame:7_a"}}), "job-42.frame:7_a");
  // Not a token: spaces, quotes, newlines, too long, empty. Never echoed.
  for (const std::string& bad :
       std::vector<std::string>{"two words", "a\"b", "line\nbreak", std::string(129, 'a'), ""}) {
    const std::string id = RequestIdFor(Metadata{{"x-request-id", bad}});
    EXPECT_NE(id, bad);
    EXPECT_EQ(id.size(), 16u) << bad;
  }
}

TEST(RequestId, ElseTheTraceIdOfATraceparent) {
  const std::string trace = "4bf92f3577b34da6a3ce929d0e0e4736";
  EXPECT_EQ(RequestIdFor(Metadata{{"traceparent", "00-" + trace + "-00f067aa0ba902b7-01"}}), trace);
  // x-request-id wins when both are valid.
  EXPECT_EQ(RequestIdFor(Metadata{{"traceparent", "00-" + trace + "-00f067aa0ba902b7-01"},
                                  {"x-request-id", "mine"}}),
            "mine");
  for (const std::string& bad :
       std::vector<std::string>{"00-" + trace + "-00f067aa0ba902b7",                    // short
                                "00-" + std::string(32, '0') + "-00f067aa0ba902b7-01",  // zero
                                "ff-" + trace + "-00f067aa0ba902b7-01",  // version ff
                                "00-4BF92F3577B34DA6A3CE929D0E0E4736-00f067aa0ba902b7-01"}) {
    EXPECT_EQ(RequestIdFor(Metadata{{"traceparent", bad}}).size(), 16u) << bad;
    EXPECT_NE(RequestIdFor(Metadata{{"traceparent", bad}}), trace) << bad;
  }
}

TEST(RequestId, ElseARandomHexId) {
  std::set<std::string> ids;
  for (int i = 0; i < 1000; ++i) {
    const std::string id = RequestIdFor(Metadata{});
    ASSERT_EQ(id.size(), 16u);
    EXPECT_EQ(id.find_first_not_of("0123456789abcdef"), std::string::npos) << id;
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 1000u);
}

}  // namespace
}  // namespace circumplex::server
