#pragma once
// One fuzz input through everything in hw/ that parses bytes from the wire: the packet decoder (fed in
// input-chosen chunk sizes), and every packet decoder above it (SIP, status conversion, SIMSTAT,
// SIM_SET_POSE, command arguments, motion commands, SYNC2). The input is also handed to the SIP and
// SIMSTAT decoders directly as packet data, so they are fuzzed without needing valid checksums.
//
// Checked invariants (a violation aborts, which libFuzzer and the regression test both catch):
// decoded packets re-encode to a packet that decodes to itself (unless it embeds a complete packet,
// the decoder's one documented exception); a decoded SIP re-encodes to the same
// fields; the decoder never holds more than one packet's bytes; statistics add up.
// Used by fuzz/codec_fuzzer.cpp and tests/hw/fuzz_regression_test.cpp.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <span>
#include <vector>

#include "speedy/hw/packet_codec.hpp"
#include "speedy/hw/pioneer_protocol.hpp"
#include "speedy/hw/sim_stat.hpp"
#include "speedy/hw/sip.hpp"
#include "speedy/robot/pioneer1.hpp"

namespace speedy::hw::fuzz {

inline void require(bool condition) {
  if (!condition) std::abort();
}

// Decodes one framed packet that the encoder produced. nullopt only for the decoder's one documented
// exception: a complete packet inside the type, data and first checksum byte is delivered in place of
// the outer one (see PacketDecoder).
inline std::optional<Packet> decodeFramed(const std::vector<std::uint8_t>& encoded) {
  PacketDecoder decoder;
  const auto packets = decoder.feed(encoded);
  require(!packets.empty());
  PacketDecoder inner_decoder;
  const bool embeds_packet =
      !inner_decoder.feed(std::span(encoded).subspan(3, encoded.size() - 4)).empty();
  if (packets.size() == 1 && decoder.stats().rejected() == 0) return packets[0];
  require(embeds_packet);
  return std::nullopt;
}

inline void checkPacket(const Packet& packet, StatusDecoder& status_decoder) {
  require(packet.data.size() <= kMaxDataBytes);
  const auto round_trip = decodeFramed(encodePacket(packet));
  require(!round_trip || *round_trip == packet);

  if (isSip(packet)) {
    const SipDecodeResult decoded = decodeSip(packet);
    if (decoded.ok) {
      if (const auto reencoded = decodeFramed(encodeSip(decoded.fields))) {
        const SipDecodeResult second = decodeSip(*reencoded);
        require(second.ok && second.fields == decoded.fields);
      }
      status_decoder.update(decoded.fields, 0.0);
    } else {
      require(!decoded.error.empty());
    }
  }
  const SimStatDecodeResult stat = decodeSimStat(packet);
  require(stat.ok || !stat.error.empty());
  std::string error;
  decodeSimSetPose(packet, &error);
  const CommandArgument argument = decodeArgument(packet);
  require(argument.kind != CommandArgument::Kind::kMalformed || !argument.error.empty());
  decodeMotionCommand(packet, &error);
  parseSync2Reply(packet);
}

inline void fuzzCodecOnce(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  StatusDecoder status_decoder(robot::pioneer1());

  // The stream, in chunks whose sizes the first byte chooses (0: all at once).
  PacketDecoder decoder;
  std::size_t delivered = 0;
  const std::size_t chunk = size > 0 ? input[0] : 0;
  for (std::size_t offset = 0; offset < size;) {
    const std::size_t take = chunk == 0 ? size - offset : std::min(chunk, size - offset);
    for (const Packet& packet : decoder.feed(input.subspan(offset, take))) {
      checkPacket(packet, status_decoder);
      ++delivered;
    }
    require(decoder.pendingBytes() < kMaxPacketBytes);
    offset += take;
  }
  require(decoder.stats().packets == delivered);

  // The decoders above the framing, on the raw input.
  const std::size_t data_size = std::min(size, kMaxDataBytes);
  for (const std::uint8_t type : {pkt::kSipMoving, pkt::kSimStat, cmd::kSimSetPose, cmd::kVel}) {
    Packet packet;
    packet.type = type;
    packet.data.assign(input.begin(), input.begin() + static_cast<long>(data_size));
    checkPacket(packet, status_decoder);
  }
}

}  // namespace speedy::hw::fuzz
