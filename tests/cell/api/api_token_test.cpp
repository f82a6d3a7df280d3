// The token file: written once with mode 0600 and 64 hex digits, read back by later runs and by
// cellctl, a configured file used as it is, and the comparison exact.
#include "cell/api/api_token.h"
#include "cell/api/event_auth.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <fstream>

namespace flexcast::cell {
namespace {

struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("api_token_" + std::to_string(::getpid()) + "_" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { std::filesystem::remove_all(path); }
  ~TempDir() { std::filesystem::remove_all(path); }
};

TEST(CellApiToken, WrittenOnceWithMode0600AndReadBack) {
  TempDir dir;
  const auto state_dir = dir.path / "state";
  std::error_code ec;
  const std::string token = load_or_create_token({}, state_dir, ec);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(token.size(), 64u);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos);
  struct stat info {};
  ASSERT_EQ(::stat(token_path_in(state_dir).c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0600);
  EXPECT_EQ(load_or_create_token({}, state_dir, ec), token);  // a restart keeps it
  EXPECT_EQ(read_token_file(token_path_in(state_dir), ec), token);
  std::error_code ec2;
  EXPECT_NE(random_token(ec2), token);
}

TEST(CellApiToken, AConfiguredFileIsUsedAndMustHoldAToken) {
  TempDir dir;
  std::filesystem::create_directories(dir.path);
  const auto file = dir.path / "my_token";
  std::ofstream(file) << "  s3cret \n";
  std::error_code ec;
  EXPECT_EQ(load_or_create_token(file, dir.path / "state", ec), "s3cret");
  EXPECT_FALSE(ec);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "state" / "token"));
  std::ofstream(file) << "\n";
  EXPECT_EQ(load_or_create_token(file, dir.path / "state", ec), "");
  EXPECT_TRUE(ec);
  EXPECT_EQ(load_or_create_token(dir.path / "missing", dir.path / "state", ec), "");
  EXPECT_TRUE(ec);
}

TEST(CellApiToken, ComparisonIsExact) {
  EXPECT_TRUE(tokens_equal("abc", "abc"));
  EXPECT_FALSE(tokens_equal("abd", "abc"));
  EXPECT_FALSE(tokens_equal("ab", "abc"));
  EXPECT_FALSE(tokens_equal("abcd", "abc"));
  EXPECT_FALSE(tokens_equal("", ""));
  EXPECT_FALSE(tokens_equal("", "abc"));
}

TEST(CellApiToken, TheEventStreamFindsTheTokenWhereABrowserCanPutIt) {
  using detail::event_stream_token;
  using detail::TokenCarrier;
  const std::string t = "0123abcd";
  EXPECT_EQ(event_stream_token("Bearer " + t, "", "/api/events", t), TokenCarrier::kHeader);
  EXPECT_EQ(event_stream_token("", "bearer, " + t, "/api/events", t), TokenCarrier::kSubprotocol);
  EXPECT_EQ(event_stream_token("", "v1 ,bearer ,  " + t + " , x", "/api/events", t),
            TokenCarrier::kSubprotocol);
  EXPECT_EQ(event_stream_token("", "", "/api/events?a=1&token=" + t + "#f", t),
            TokenCarrier::kQuery);
  EXPECT_EQ(event_stream_token("Bearer x", "bearer, x", "/api/events?token=x", t),
            TokenCarrier::kNone);
  EXPECT_EQ(event_stream_token("", t + ", bearer", "/api/events", t), TokenCarrier::kNone);
  EXPECT_EQ(event_stream_token("", "", "/api/events?token=", t), TokenCarrier::kNone);
  EXPECT_EQ(event_stream_token("", "", "/api/events?xtoken=" + t, t), TokenCarrier::kNone);
  EXPECT_EQ(detail::query_value("/x?a=1&b=2", "b"), "2");
  EXPECT_EQ(detail::query_value("/x?a", "a"), "");
}

}  // namespace
}  // namespace flexcast::cell
