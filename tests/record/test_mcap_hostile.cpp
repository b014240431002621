// Hostile MCAP files against `mca mcap info|echo|recover` and the reader under them: each file
// is wrong in one way (JSON nested 100,000 deep, a FIFO, a 2 GB hole, a summary or record of
// gigabytes, a channel id defined twice, a damaged summary CRC, OUT naming IN), and each child
// runs under a memory limit and a timeout. Every one must end with a message saying what is
// wrong (exit 1, or 2 for a usage error) - never a crash, a hang or gigabytes read.
#include <sys/stat.h>

#include <chrono>

#include "hostile_support.h"
#include "mca/mcap.h"

using namespace mca::test::hostile;
namespace mcap = mca::mcap;

namespace {
// A 2 GB sparse file (no disk used): `head` at the start, zeros, `tail` at the very end.
std::string sparse_file(const TempDir& d, const std::string& name, const std::string& head, const std::string& tail,
                        uint64_t size = uint64_t(2) << 30) {
  const std::string p = d / name;
  write_file(p, head);
  fs::resize_file(p, size - tail.size());
  std::ofstream(p, std::ios::binary | std::ios::app) << tail;
  return p;
}

// A good recording made by our writer: one vector channel /v with elements a, b, 20 messages.
std::string good_file(const std::string& p) {
  mcap::Writer w(p);
  uint16_t s = w.add_schema("mca.test.so", "jsonschema", vector_schema({"a", "b"}));
  uint16_t c = w.add_channel(s, "/v", "json", {{"kind", "vector"}});
  for (uint32_t i = 0; i < 20; ++i) {
    const std::string m = "{\"a\":" + std::to_string(i) + ",\"b\":1}";
    w.write(c, i, 1000000ULL * i, 1000000ULL * i, m.data(), m.size());
  }
  w.finish();
  return p;
}
}  // namespace

// A CSV column holding JSON nested 100,000 deep is refused (it crashed the recursive printer);
// a text value is one quoted CSV field, so that commas, quotes and line breaks stay in it.
TEST(McapHostile, CsvNeverRecursesAndQuotesText) {
  TempDir d("csv");
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string f = d / "deep.mcap";
  {  // indexed, as mcakit writes them
    mcap::Writer w(f);
    const uint16_t c = w.add_channel(w.add_schema("mca.t.so", "jsonschema", vector_schema({"a", "b"})), "/v", "json");
    const std::string text = "{\"a\":1,\"b\":\"x,\\\"y\\\"\\nz\"}", nested = "{\"a\":" + deep + ",\"b\":2}";
    w.write(c, 0, 0, 0, text.data(), text.size());
    w.write(c, 1, 1000, 1000, nested.data(), nested.size());
    w.finish();
  }
  Result r = run_mca("mcap echo " + f + " /v --csv");
  EXPECT_EQ(r.code, 1) << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find("message 1 of /v is not a JSON object (JSON nested deeper than 32 levels)"), std::string::npos)
      << r.out.substr(0, 2000);
  EXPECT_NE(r.out.find("0.000000000,0,1,\"x,\"\"y\"\"\nz\"\n"), std::string::npos) << r.out.substr(0, 2000);
  // the plain echo prints the data as it is, deep or not
  Result plain = run_mca("mcap echo " + f + " /v");
  EXPECT_EQ(plain.code, 0) << plain.out.substr(0, 500);
}

// A FIFO is refused before it is opened: no command waits for a writer that never comes.
TEST(McapHostile, FifoIsRefusedWithoutBlocking) {
  TempDir d("fifo");
  const std::string p = d / "pipe.mcap";
  ASSERT_EQ(mkfifo(p.c_str(), 0600), 0);
  for (const std::string& args : {"mcap info " + p, "mcap echo " + p + " /v", "mcap recover " + p + " " + d / "out.mcap"}) {
    Result r = run_mca(args);
    EXPECT_EQ(r.code, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find(p + ": not a regular file (a FIFO)"), std::string::npos) << args << ": " << r.out;
  }
}

// A 2 GB hole between the Header and the Footer: zeros are not records. info stops at once,
// recover keeps what came before and says where the data ended.
TEST(McapHostile, SparseFileIsDamageAndTakesNoTime) {
  TempDir d("sparse");
  const std::string p = sparse_file(d, "hole.mcap", header(), footer());
  const auto t0 = std::chrono::steady_clock::now();
  Result info = run_mca("mcap info " + p);
  EXPECT_EQ(info.code, 1) << info.out;
  EXPECT_NE(info.out.find("zero-length records of unknown opcodes in a row"), std::string::npos) << info.out;
  Result rec = run_mca("mcap recover " + p + " " + d / "out.mcap");
  EXPECT_EQ(rec.code, 0) << rec.out;
  EXPECT_NE(rec.out.find("the input ended: 16 zero-length records of unknown opcodes in a row up to offset"),
            std::string::npos)
      << rec.out;
  EXPECT_EQ(run_mca("mcap info " + d / "out.mcap").code, 0);
  // block reads and the zero-run rule: seconds at most, where one pread per 9 bytes took minutes
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(30));
}

// A summary of 2 GB, a chunk claiming 3 GB: refused by the 1 GiB limit, not read.
TEST(McapHostile, SummaryAndRecordsAreBoundedByTheLimit) {
  TempDir d("big");
  const std::string h = header();
  const std::string big_summary = sparse_file(d, "summary.mcap", h + data_end(), footer(h.size() + 13, 1));
  Result r = run_mca("mcap info " + big_summary);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bytes is larger than the 1 GiB this reader takes"), std::string::npos) << r.out;
  const uint64_t claim = uint64_t(3) << 30;
  const std::string chunk_head = std::string(1, '\x06') + le(claim, 8);
  const std::string big_record = sparse_file(d, "record.mcap", h + chunk_head, "", claim + 4096);
  Result rec = run_mca("mcap recover " + big_record + " " + d / "out.mcap");
  EXPECT_EQ(rec.code, 0) << rec.out;
  EXPECT_NE(rec.out.find("claims 3221225472 bytes, more than the 1 GiB this reader takes in one record"), std::string::npos)
      << rec.out;
  Result info = run_mca("mcap info " + big_record);
  EXPECT_EQ(info.code, 1) << info.out;
}

// Two channel records with one id and different topics: refused, both offsets named (the
// second silently won, and echo then said the first topic did not exist).
TEST(McapHostile, DuplicateChannelIdsAreRefusedWithOffsets) {
  TempDir d("dup");
  const std::string s = schema(1, "mca.t.so", vector_schema({"a"}));
  const std::string c1 = channel(1, 1, "/first"), c2 = channel(1, 1, "/second");
  const std::string f = d / "dup.mcap";
  write_file(f, plain_file(s + c1 + c2 + message(1, 0, 0, "{\"a\":1}")));
  const size_t at1 = header().size() + s.size(), at2 = at1 + c1.size();
  const std::string want = "channel id 1 is defined twice: topic '/first' at offset " + std::to_string(at1) +
                           " and topic '/second' here";
  for (const char* cmd : {"mcap info ", "mcap echo "}) {
    Result r = run_mca(cmd + f + (std::string(cmd) == "mcap echo " ? " /first" : ""));
    EXPECT_EQ(r.code, 1) << cmd << r.out;
    EXPECT_NE(r.out.find("at offset " + std::to_string(at2) + ": " + want), std::string::npos) << cmd << r.out;
  }
  Result rec = run_mca("mcap recover " + f + " " + d / "out.mcap");
  EXPECT_EQ(rec.code, 0) << rec.out;
  EXPECT_NE(rec.out.find(want), std::string::npos) << rec.out;
  // in the summary (where the second silently won, and echo said /first did not exist)
  const std::string data = header() + s + c1 + message(1, 0, 0, "{\"a\":1}") + data_end();
  write_file(f, data + s + c1 + c2 + footer(data.size()));
  Result e = run_mca("mcap echo " + f + " /first");
  EXPECT_EQ(e.code, 1) << e.out;
  EXPECT_NE(e.out.find("at offset " + std::to_string(data.size() + s.size() + c1.size()) +
                       ": channel id 1 is defined twice: topic '/first' at offset " +
                       std::to_string(data.size() + s.size()) + " and topic '/second' here"),
            std::string::npos)
      << e.out;
  // the same definition twice (data section and summary both have it) is fine
  write_file(f, plain_file(s + c1 + c1 + message(1, 0, 0, "{\"a\":1}")));
  EXPECT_EQ(run_mca("mcap echo " + f + " /first").code, 0);
}

// recover reads the data section only: the file whose summary CRC is damaged is rebuilt.
TEST(McapHostile, RecoverDoesNotNeedTheSummaryItRebuilds) {
  TempDir d("crc");
  const std::string f = good_file(d / "good.mcap");
  std::string bytes = read_file(f);
  bytes[bytes.size() - 8 - 4] ^= 0x5A;  // the Footer's summary CRC
  write_file(f, bytes);
  Result info = run_mca("mcap info " + f);
  EXPECT_EQ(info.code, 1) << info.out;
  EXPECT_NE(info.out.find("summary CRC mismatch"), std::string::npos) << info.out;
  Result rec = run_mca("mcap recover " + f + " " + d / "out.mcap");
  EXPECT_EQ(rec.code, 0) << rec.out;
  EXPECT_NE(rec.out.find("recovered 20 messages"), std::string::npos) << rec.out;
  EXPECT_NE(rec.out.find("the input was complete"), std::string::npos) << rec.out;
  Result again = run_mca("mcap info " + d / "out.mcap");
  EXPECT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("messages:    20"), std::string::npos) << again.out;
}

// OUT naming IN by another path (./x, a symlink, a hard link) is refused, and the input is
// never written over: by the tool (exit 2) and by mcap::recover itself.
TEST(McapHostile, RecoverNeverWritesOverItsInput) {
  TempDir d("self");
  const std::string f = good_file(d / "x.mcap");
  const std::string before = read_file(f);
  fs::create_symlink(f, d / "link.mcap");
  fs::create_hard_link(f, d / "hard.mcap");
  for (const std::string& out : {d.dir.string() + "/./x.mcap", d / "link.mcap", d / "hard.mcap"}) {
    Result r = run_mca("mcap recover " + f + " " + out);
    EXPECT_EQ(r.code, 2) << out << ": " << r.out;
    EXPECT_NE(r.out.find("IN and OUT must be different files"), std::string::npos) << out << ": " << r.out;
    try {
      mcap::recover(f, out, mcap::Compression::kNone);
      ADD_FAILURE() << "mcap::recover wrote over its input through " << out;
    } catch (const mcap::Error& e) {
      EXPECT_NE(std::string(e.what()).find("refusing to write"), std::string::npos) << e.what();
    }
    EXPECT_EQ(read_file(f), before) << out;
  }
}
