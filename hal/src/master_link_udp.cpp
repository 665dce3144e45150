#include "ntrfc/hal/master_link_udp.hpp"

#include <sodium.h>

#include <chrono>
#include <cstring>

namespace ntrfc::hal::master_udp {
namespace {

static_assert(crypto_auth_KEYBYTES == kKeyBytes && crypto_auth_BYTES == kTagBytes, "libsodium's crypto_auth sizes");

void put16(std::uint8_t* p, std::int16_t v) {
  const auto u = static_cast<std::uint16_t>(v);
  p[0] = static_cast<std::uint8_t>(u >> 8);
  p[1] = static_cast<std::uint8_t>(u);
}
std::int16_t get16(const std::uint8_t* p) { return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1])); }

void header(std::uint8_t* p, std::uint8_t type, std::uint64_t seq) {
  p[0] = 'N';
  p[1] = 'M';
  p[2] = kVersion;
  p[3] = type;
  for (int i = 0; i < 8; ++i) p[4 + i] = static_cast<std::uint8_t>(seq >> (56 - 8 * i));
}

bool header_ok(const std::uint8_t* p, std::uint8_t type) { return p[0] == 'N' && p[1] == 'M' && p[2] == kVersion && p[3] == type; }

std::uint64_t seq_of(const std::uint8_t* p) {
  std::uint64_t s = 0;
  for (int i = 0; i < 8; ++i) s = (s << 8) | p[4 + i];
  return s;
}

void sign(const Key& key, std::uint8_t* p, std::size_t body) { crypto_auth(p + body, p, body, key.data()); }
bool verify(const Key& key, const std::uint8_t* p, std::size_t body) { return crypto_auth_verify(p + body, p, body, key.data()) == 0; }

}  // namespace

std::uint64_t first_sequence() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

bool send_command(DatagramLink& link, const Key& key, std::uint64_t& seq, const std::array<double, 6>& twist, double rate_lsb,
                  std::uint8_t flags, bool& clipped) {
  Command c;
  c.seq = ++seq;
  for (std::size_t a = 0; a < 6; ++a) c.counts[a] = master_link::to_counts(twist[a], rate_lsb, clipped);
  c.flags = flags;
  const auto b = encode(key, c);
  return link.send(b.data(), b.size());
}

bool receive_reflection(DatagramLink& link, const Key& key, std::array<double, 3>& F_N, std::uint64_t& refused) {
  std::uint8_t buf[kReflectBytes + 1];
  for (int guard = 0; guard < 64; ++guard) {
    const long n = link.receive(buf, sizeof buf);
    if (n < 0) return false;
    Reflection r;
    if (decode(key, buf, static_cast<std::size_t>(n), r) != Verdict::kOk) {
      ++refused;
      continue;
    }
    for (std::size_t i = 0; i < 3; ++i) F_N[i] = r.counts[i] * master_link::kForceLsb;
    return true;
  }
  return false;
}

bool available() {
  static const bool ok = sodium_init() >= 0;  // thread-safe, idempotent
  return ok;
}

std::array<std::uint8_t, kCommandBytes> encode(const Key& key, const Command& c) {
  std::array<std::uint8_t, kCommandBytes> b{};
  header(b.data(), kCommand, c.seq);
  for (int i = 0; i < 6; ++i) put16(b.data() + kHeaderBytes + 2 * i, c.counts[static_cast<std::size_t>(i)]);
  b[kHeaderBytes + 12] = c.flags;
  if (available()) sign(key, b.data(), kCommandBytes - kTagBytes);
  return b;
}

std::array<std::uint8_t, kReflectBytes> encode(const Key& key, const Reflection& r) {
  std::array<std::uint8_t, kReflectBytes> b{};
  header(b.data(), kReflect, r.seq);
  for (int i = 0; i < 3; ++i) put16(b.data() + kHeaderBytes + 2 * i, r.counts[static_cast<std::size_t>(i)]);
  if (available()) sign(key, b.data(), kReflectBytes - kTagBytes);
  return b;
}

Verdict decode(const Key& key, const std::uint8_t* p, std::size_t n, Command& out) {
  if (n != kCommandBytes || !header_ok(p, kCommand)) return Verdict::kMalformed;
  const std::uint8_t flags = p[kHeaderBytes + 12];
  if ((flags & ~(master_link::kEstopBit | master_link::kResetBit)) != 0) return Verdict::kMalformed;
  if (!available() || !verify(key, p, kCommandBytes - kTagBytes)) return Verdict::kForged;
  out.seq = seq_of(p);
  for (int i = 0; i < 6; ++i) out.counts[static_cast<std::size_t>(i)] = get16(p + kHeaderBytes + 2 * i);
  out.flags = flags;
  return Verdict::kOk;
}

Verdict decode(const Key& key, const std::uint8_t* p, std::size_t n, Reflection& out) {
  if (n != kReflectBytes || !header_ok(p, kReflect)) return Verdict::kMalformed;
  if (!available() || !verify(key, p, kReflectBytes - kTagBytes)) return Verdict::kForged;
  out.seq = seq_of(p);
  for (int i = 0; i < 3; ++i) out.counts[static_cast<std::size_t>(i)] = get16(p + kHeaderBytes + 2 * i);
  return Verdict::kOk;
}

}  // namespace ntrfc::hal::master_udp
