// The broker's shard codec (server/http/shard_codec.h) on bodies a worker token holder could
// send: a round trip is exact, and enums out of their range, truncated bodies and trailing bytes
// are refused with a reason instead of reaching the merge (which indexes tables by the enums).
#include "server/http/shard_codec.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace rotordem::server {
namespace {

ShardResult one_speed_shard() {
  ShardResult shard;
  shard.job_id = std::string(32, 'a');
  shard.shard = 3;
  shard.first = 6;
  shard.count = 1;
  shard.worker = "w0";
  shard.speeds.resize(1);
  shard.speeds[0].speed_rpm = 4600.0;
  shard.speeds[0].run.integrator = core::IntegratorKind::rk4;
  return shard;
}

void expect_refused(const std::string& body, const std::string& words) {
  try {
    decode_shard(body);
    FAIL() << "decoded a body that should be refused (" << words << ")";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
  }
}

TEST(ShardCodec, RoundTripIsExact) {
  const ShardResult shard = one_speed_shard();
  const ShardResult back = decode_shard(encode_shard(shard));
  EXPECT_EQ(back.job_id, shard.job_id);
  EXPECT_EQ(back.first, 6);
  ASSERT_EQ(back.speeds.size(), 1u);
  EXPECT_EQ(back.speeds[0].speed_rpm, 4600.0);
  EXPECT_EQ(back.speeds[0].run.integrator, core::IntegratorKind::rk4);
}

TEST(ShardCodec, EnumsOutOfRangeAreRefused) {
  ShardResult shard = one_speed_shard();
  shard.speeds[0].run.integrator = static_cast<core::IntegratorKind>(99);
  expect_refused(encode_shard(shard), "not a value of one of its enums");
  shard = one_speed_shard();
  shard.status = static_cast<ShardStatus>(7);
  expect_refused(encode_shard(shard), "not a value of one of its enums");
  shard = one_speed_shard();
  shard.speeds[0].run.status = static_cast<core::RunStatus>(-1);
  expect_refused(encode_shard(shard), "not a value of one of its enums");
}

TEST(ShardCodec, TruncatedOrPaddedBodiesAreRefused) {
  const std::string body = encode_shard(one_speed_shard());
  for (const std::size_t cut : {body.size() - 1, body.size() / 2, std::size_t{5}}) {
    EXPECT_THROW(decode_shard(body.substr(0, cut)), std::runtime_error) << cut;
  }
  expect_refused(body + "x", "bytes after its end");
  expect_refused("RDSX" + body.substr(4), "no RDSH header");
}

}  // namespace
}  // namespace rotordem::server
