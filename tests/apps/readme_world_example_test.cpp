// The README's second example, kept compiling and passing here: the frame `synmov render`
// writes, got in memory from world/, and checked against the program's own files.
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <synmov/raster.h>
#include <synmov/world.h>

TEST_SUITE("apps") {
  TEST_CASE("readme example: world/ gives the frame the CLI writes, people and shadows included") {
    // --- README: begin ---
    synmov::World world(synmov::builtin_museum());  // statics built once; people on demand
    const synmov::Camera cam = world.scene().find_camera("cam_entrance")->resized(160, 120);
    auto renderer = synmov::make_software_renderer();
    synmov::RenderOptions opts;
    opts.channels = synmov::kChannelRgb | synmov::kChannelInstance | synmov::kChannelLabels;

    // Frame 100 (t = 100 / fps = 4 s): the pixels of
    //   synmov render --frames 100:101 --cameras cam_entrance --size 160x120 --channels ...
    const synmov::FrameBuffers fb = world.render(*renderer, 100, cam, opts);
    // --- README: end ---

    long people = 0, shadow = 0;
    for (std::uint16_t id : fb.instance.pixels) people += id != 0;
    for (std::uint8_t l : fb.labels.pixels) shadow += l == 50;
    REQUIRE(people > 100);  // the family is in view
    CHECK(shadow > 0);      // and casts shadows

    namespace fs = std::filesystem;
    const fs::path out = fs::path(SYNMOV_BINARY_DIR) / "test-scratch" / "readme_world";
    fs::remove_all(out);
    const std::string cmd = std::string(SYNMOV_EXE) +
                            " render --frames 100:101 --cameras cam_entrance --size 160x120 "
                            "--channels rgb,instance,labels --threads 2 --quiet --out " +
                            out.string() + " > /dev/null";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const fs::path dir = out / "cam_entrance";
    CHECK(synmov::read_image8(dir / "rgb" / "000100.png").pixels == fb.rgb.pixels);
    CHECK(synmov::read_image16(dir / "instance" / "000100.png").pixels == fb.instance.pixels);
    CHECK(synmov::read_image8(dir / "labels" / "000100.png").pixels == fb.labels.pixels);
  }
}
