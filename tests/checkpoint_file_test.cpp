#include <catch2/catch.hpp>

#include <fstream>

#include "learn/checkpoint_file.hpp"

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
