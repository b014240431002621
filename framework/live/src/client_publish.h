// Client publishing (the "clientPublish" capability, only with live.allow_writes): a client
// advertises channels on the inputs of a module (/<module path>/si or /ci, JSON encoded), then
// sends message data {"element": number, ...} on them, which goes to the part through
// ProtocolContext::set_value (Part::set_value: taken at the next cycle boundary).
#pragma once
#include <cstdint>
#include <map>
#include <string>

#include "protocol.h"

namespace mca::live {

// A client's advertised channels: its channel id -> the index of the si/ci channel.
using ClientChannels = std::map<uint32_t, size_t>;

void client_advertise(const json& request, const ProtocolContext& ctx, ClientChannels& mine, Outcome& out);
void client_unadvertise(const json& request, ClientChannels& mine, Outcome& out);
// A binary frame from the client (opcode, u32 client channel id, JSON payload).
void client_message_data(const std::string& frame, const ProtocolContext& ctx, const ClientChannels& mine,
                         Outcome& out);

}  // namespace mca::live
