#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>
#include <vector>

#include "spa/learn/checkpoint_file.hpp"

namespace fs = std::filesystem;

namespace {

fs::path write_sample(const fs::path& dir) {
  fs::create_directories(dir);
  const auto path = dir / "c.ckpt";
  spa::CheckpointWriter w(path, 1);
  const std::vector<float> v = {1.5f, -2.0f, 3.25f};
  w.put("floats", v.data(), v.size() * sizeof(float));
  w.put("text", "hello");
  w.commit();
  return path;
}

}  // namespace

TEST_CASE("checkpoint file: round trip", "[checkpoint_file]") {
  const auto path = write_sample(fs::temp_directory_path() / "spa_ckpt_rt");
  spa::CheckpointReader r(path);
  CHECK(r.flags() == 1);
  std::vector<float> v(3);
  r.get("floats", v.data(), 12);
  CHECK(v[2] == 3.25f);
  CHECK(r.get_text("text") == "hello");
  CHECK_THROWS_WITH(r.get("floats", v.data(), 8), Catch::Contains("12 bytes, expected 8"));
  CHECK_THROWS_WITH(r.get_text("nope"), Catch::Contains("no record 'nope'"));
}

TEST_CASE("checkpoint file: truncation, corruption and foreign files are rejected",
          "[checkpoint_file]") {
  const auto dir = fs::temp_directory_path() / "spa_ckpt_bad";
  const auto path = write_sample(dir);
  const auto size = fs::file_size(path);

  fs::copy_file(path, dir / "t.ckpt", fs::copy_options::overwrite_existing);
  fs::resize_file(dir / "t.ckpt", size - 3);
  CHECK_THROWS_WITH(spa::CheckpointReader(dir / "t.ckpt"), Catch::Contains("truncated"));

  fs::copy_file(path, dir / "x.ckpt", fs::copy_options::overwrite_existing);
  {
    std::fstream f(dir / "x.ckpt", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(size - 2));
    f.put('Z');
  }
  CHECK_THROWS_WITH(spa::CheckpointReader(dir / "x.ckpt"), Catch::Contains("corrupted"));

  std::ofstream(dir / "j.ckpt") << "{\"not\": \"a checkpoint\"}";
  CHECK_THROWS_WITH(spa::CheckpointReader(dir / "j.ckpt"), Catch::Contains("bad magic"));
  CHECK_THROWS_AS(spa::CheckpointReader(dir / "missing.ckpt"), std::invalid_argument);
}

TEST_CASE("checkpoint file: an older format version is named as such", "[checkpoint_file]") {
  const auto path = write_sample(fs::temp_directory_path() / "spa_ckpt_v2");
  {
    // the version field follows the 16-byte magic; a version-2 file, as spa-cli wrote before
    // the networks were stored as named tensors (its checksum covers the payload only)
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    const std::uint32_t v2 = 2;
    f.seekp(16);
    f.write(reinterpret_cast<const char*>(&v2), 4);
  }
  CHECK_THROWS_WITH(spa::CheckpointReader(path),
                    Catch::Contains("format version 2, expected 3") &&
                        Catch::Contains("older spa-cli") && Catch::Contains("named tensors"));
}

TEST_CASE("checkpoint file: networks as named tensors, shapes checked by name", "[checkpoint_file]") {
  const auto dir = fs::temp_directory_path() / "spa_ckpt_tensors";
  fs::create_directories(dir);
  spa::nn::Parameters p(2);
  p.add("layer0.weight", 3, 4);
  p.add("layer0.bias", 1, 4);
  for (std::int64_t k = 0; k < p.size(); ++k) p.values()[k] = 0.5f * static_cast<float>(k);
  spa::FlatAdam adam(p.size(), {});
  adam.first_moment()[7] = 2.0f;
  adam.set_steps(5);
  {
    spa::CheckpointWriter w(dir / "n.ckpt");
    spa::save_network(w, "net", p, adam);
    w.commit();
  }
  spa::CheckpointReader r(dir / "n.ckpt");
  // one record per tensor: [groups, rows, cols] as int64, then the floats
  CHECK(r.size_of("net.layer0.weight") == 3 * 8 + 2 * 3 * 4 * 4);
  CHECK(r.size_of("net_adam.m.layer0.bias") == 3 * 8 + 2 * 4 * 4);
  spa::nn::Parameters q(2);
  q.add("layer0.weight", 3, 4);
  q.add("layer0.bias", 1, 4);
  spa::FlatAdam adam2(q.size(), {});
  spa::load_network(r, "net", q, adam2);
  CHECK(std::equal(p.values(), p.values() + p.size(), q.values()));
  CHECK(adam2.first_moment()[7] == 2.0f);
  CHECK(adam2.steps() == 5);
  // another shape: the tensor and both shapes named
  spa::nn::Parameters wide(2);
  wide.add("layer0.weight", 5, 4);
  wide.add("layer0.bias", 1, 4);
  std::vector<float> sink(wide.size());
  CHECK_THROWS_WITH(spa::load_tensors(r, "net", wide, sink.data()),
                    Catch::Contains("'net.layer0.weight'") && Catch::Contains("[2, 3, 4]") &&
                        Catch::Contains("[2, 5, 4]"));
  spa::nn::Parameters other(2);
  other.add("layer9.weight", 3, 4);
  CHECK_THROWS_WITH(spa::load_tensors(r, "net", other, sink.data()),
                    Catch::Contains("no record 'net.layer9.weight'"));
}
