// Two DatagramLink endpoints joined in process (tests, fuzzing): what one end sends the other
// receives, in order, up to `Depth` datagrams of at most `MaxBytes` each in flight per direction
// (a full queue drops the datagram and send() says so). No heap.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "ntrfc/hal/net/datagram.hpp"

namespace ntrfc::hal {

template <std::size_t MaxBytes = 64, std::size_t Depth = 32>
class DatagramPipe {
  struct Queue {
    std::array<std::array<std::uint8_t, MaxBytes>, Depth> data{};
    std::array<std::size_t, Depth> len{};
    std::size_t head = 0, count = 0;
    bool push(const std::uint8_t* p, std::size_t n) {
      if (count == Depth || n > MaxBytes) return false;
      const std::size_t i = (head + count) % Depth;
      std::memcpy(data[i].data(), p, n);
      len[i] = n;
      ++count;
      return true;
    }
    long pop(std::uint8_t* out, std::size_t capacity) {
      if (count == 0) return -1;
      const std::size_t n = len[head];
      std::memcpy(out, data[head].data(), n < capacity ? n : capacity);
      head = (head + 1) % Depth;
      --count;
      return n > capacity ? static_cast<long>(capacity) + 1 : static_cast<long>(n);
    }
  };

 public:
  class End final : public DatagramLink {
   public:
    End(Queue& out, Queue& in) : out_(out), in_(in) {}
    bool send(const std::uint8_t* data, std::size_t n) override { return out_.push(data, n); }
    long receive(std::uint8_t* buf, std::size_t capacity) override { return in_.pop(buf, capacity); }

   private:
    Queue& out_;
    Queue& in_;
  };

  End& a() { return a_; }
  End& b() { return b_; }

 private:
  Queue ab_, ba_;
  End a_{ab_, ba_}, b_{ba_, ab_};
};

}  // namespace ntrfc::hal
