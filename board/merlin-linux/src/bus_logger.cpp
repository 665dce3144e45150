#include "ntrfc/board/bus_logger.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>

namespace ntrfc::board {

std::string BusLogger::pcap_path_for(const std::string& path, const std::string& bus_name, std::size_t buses) {
  const std::size_t at = path.find("{bus}");
  if (at != std::string::npos) return path.substr(0, at) + bus_name + path.substr(at + 5);
  if (buses <= 1) return path;
  const std::size_t slash = path.rfind('/'), dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + "." + bus_name;
  return path.substr(0, dot) + "." + bus_name + path.substr(dot);
}

std::string BusLogger::open(const std::string& pcap_path, const std::string& candump_path, const std::vector<std::string>& interfaces,
                            const std::vector<std::string>& bus_names) {
  ifaces_ = interfaces;
  if (ifaces_.size() > kMaxBuses) return "log: at most " + std::to_string(kMaxBuses) + " buses are logged";
  if (!pcap_path.empty()) {
    for (std::size_t b = 0; b < ifaces_.size(); ++b) {
      const std::string name = b < bus_names.size() ? bus_names[b] : ifaces_[b];
      const std::string err = pcap_[b].open(pcap_path_for(pcap_path, name, ifaces_.size()));
      if (!err.empty()) return "log.pcap: " + err;
    }
  }
  if (!candump_path.empty()) {
    candump_.open(candump_path);
    if (!candump_) return "log.candump: cannot write " + candump_path + ": " + std::strerror(errno);
  }
  return "";
}

void BusLogger::drain() {
  hal::LoggedFrame l;
  while (log_.pop(l)) {
    const std::size_t b = l.bus < ifaces_.size() ? l.bus : 0;
    if (pcap_[b].is_open()) pcap_[b].write(l.frame);
    if (candump_.is_open()) candump_ << hal::format_candump(l.frame, ifaces_.empty() ? "can0" : ifaces_[b]) << '\n';
    written_.fetch_add(1);
  }
}

void BusLogger::start() {
  running_ = true;
  thread_ = std::thread([this] {
    while (running_.load()) {
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    drain();
  });
}

void BusLogger::stop() {
  if (thread_.joinable()) {
    running_ = false;
    thread_.join();
  }
  drain();
  for (auto& p : pcap_) p.close();
  if (candump_.is_open()) candump_.close();
}

}  // namespace ntrfc::board
