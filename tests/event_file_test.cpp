// TensorBoard's event files (libspa/core/event_file.cpp): CRC-32C against its check value, the
// record framing and an Event's bytes against hand-encoded ones (from event.proto and
// summary.proto's field numbers), the writer's file, and trimming a resumed run's events.

#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "spa/core/event_file.hpp"
#include "test_files.hpp"

namespace {

std::string hex(const std::string& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : bytes) out += {digits[c >> 4], digits[c & 15]};
  return out;
}

std::string slurp_binary(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("event file: CRC-32C and TFRecord's masked CRC, by hand", "[event_file]") {
  // the CRC-32C check value (RFC 3720, B.4)
  CHECK(spa::crc32c("123456789", 9) == 0xE3069283u);
  // masked: rotate right 15, + 0xa282ead8; of nothing, the constant itself
  CHECK(spa::masked_crc32c("", 0) == 0xa282ead8u);
  const char zeros[8] = {};
  CHECK(spa::masked_crc32c(zeros, 8) == 0x07980329u);
  // continuing a CRC over a split equals the whole
  CHECK(spa::crc32c("6789", 4, spa::crc32c("12345", 5)) == 0xE3069283u);
}

TEST_CASE("event file: an Event's bytes and its record, by hand", "[event_file]") {
  // Event { wall_time (1, fixed64) 2.0; step (2, varint) 3; summary (5) { value (1) { tag (1)
  // "a"; simple_value (2, fixed32) 1.5f } } }
  const std::string e = spa::scalar_event("a", 3, 1.5f, 2.0);
  CHECK(hex(e) == "09000000000000004010032a0a0a080a0161150000c03f");
  // length 23 (uint64 LE), its masked CRC, the data, the data's masked CRC
  CHECK(hex(spa::tf_record(e)) == "1700000000000000e7cef81e" + hex(e) + "ed906af8");
  // the file-version event: wall_time, file_version (3) "brain.Event:2"
  CHECK(hex(spa::file_version_event(0.0)) == "0900000000000000001a0d627261696e2e4576656e743a32");
  // what trim_event_files reads back of an event
  const spa::EventHead h = spa::read_event_head(e);
  CHECK(h.step == 3);
  CHECK(h.tag == "a");
  // the hparams summary is tagged for the HParams plugin and carries its name
  const std::string hp = spa::hparams_event({{"learner.gamma", 0.95}, {"learner.algo", std::string("spa-marl")},
                                             {"ppo.agent_id", false}},
                                            "", 5.0);
  CHECK(spa::read_event_head(hp).tag == "_hparams_/session_start_info");
  CHECK(hp.find("hparams") != std::string::npos);
  CHECK(hp.find("learner.algo") != std::string::npos);
}

TEST_CASE("event file: the writer's file, and a resumed run's events cut back", "[event_file]") {
  const auto dir = spa::test::fresh_dir("event_file_writer");
  std::filesystem::path first;
  {
    spa::EventFileWriter w(dir / "tb", 1000.0);
    first = w.path();
    CHECK(first.filename().string().rfind("events.out.tfevents.1000.", 0) == 0);
    for (int step = 10; step <= 40; step += 10) w.scalar("train/return", step, step * 0.5, 1000.0 + step);
    w.scalar("eval/success_rate", 40, 0.75, 1041.0);
    w.flush();
    CHECK(w.bytes() == static_cast<std::int64_t>(std::filesystem::file_size(first)));
  }
  const std::string whole = slurp_binary(first);
  CHECK(whole.substr(12, spa::file_version_event(1000.0).size()) == spa::file_version_event(1000.0));
  // a second writer in the same second takes another name
  {
    spa::EventFileWriter again(dir / "tb", 1000.0);
    CHECK(again.path() != first);
  }
  // a resume at step 30: the steps above go; at step 40 with "eval/" dropped at the maximum
  auto changed = spa::trim_event_files(dir / "tb", 30, "");
  REQUIRE(changed.size() == 1);
  CHECK(changed[0] == first);
  const std::string trimmed = slurp_binary(first);
  CHECK(trimmed.size() == whole.size() - spa::tf_record(spa::scalar_event("train/return", 40, 20.0f, 1040.0)).size() -
                              spa::tf_record(spa::scalar_event("eval/success_rate", 40, 0.75f, 1041.0)).size());
  CHECK(whole.compare(0, trimmed.size(), trimmed) == 0);
  CHECK(spa::trim_event_files(dir / "tb", 30, "").empty());  // nothing more to cut
  CHECK(spa::trim_event_files(dir / "tb", 30, "train/").size() == 1);  // the step-30 training event
  // a record cut short by a kill ends the file there
  {
    std::ofstream out(first, std::ios::binary | std::ios::app);
    out << spa::tf_record(spa::scalar_event("train/return", 5, 1.0f, 1.0)).substr(0, 10);
  }
  CHECK(spa::trim_event_files(dir / "tb", 100, "").size() == 1);
  CHECK(std::filesystem::file_size(first) + 0 == slurp_binary(first).size());
}
