// geomloss_synthetic_preview [OUT_DIR] [WIDTH HEIGHT] [SEED]
// Renders a few frames of each preset and writes contact sheets (images, depth, and the
// visible scene points marked) to OUT_DIR (default /tmp/synth_preview), so a person can look.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "geomloss/synthetic/contact_sheet.h"
#include "geomloss/synthetic/presets.h"
#include "geomloss/synthetic/render.h"
#include "geomloss/synthetic/visibility.h"

namespace gs = geomloss::synthetic;

int main(int argc, char** argv) {
  try {
    const std::string out = argc > 1 ? argv[1] : "/tmp/synth_preview";
    const int width = argc > 3 ? std::atoi(argv[2]) : 160;
    const int height = argc > 3 ? std::atoi(argv[3]) : 120;
    gs::PresetOptions po;
    po.seed = argc > 4 ? std::strtoull(argv[4], nullptr, 10) : 1;
    std::filesystem::create_directories(out);
    for (const std::string& name : gs::preset_names()) {
      const auto t0 = std::chrono::steady_clock::now();
      const gs::SyntheticDataset ds = gs::make_preset(name, po);
      const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const gs::Camera cam = gs::Camera::with_hfov(width, height, 60);
      std::vector<gs::RgbImage> images, depths, marked;
      std::size_t observations = 0;
      int rendered = 0;
      double render_s = 0;
      for (const auto& seq : ds.sequences) {
        for (std::size_t k = 0; k < seq.frames.size(); k += seq.frames.size() / 3 + 1) {
          const auto r0 = std::chrono::steady_clock::now();
          const gs::Render r = gs::render(ds.scene, cam, seq.frames[k]);
          render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
          ++rendered;
          const auto obs = gs::visible_points(ds.scene, ds.points, cam, seq.frames[k], r);
          observations += obs.size();
          std::vector<Eigen::Vector2d> uv;
          for (const auto& o : obs) uv.emplace_back(o.u, o.v);
          images.push_back(r.image);
          depths.push_back(gs::depth_preview(r));
          marked.push_back(gs::mark_points(r.image, uv));
        }
      }
      gs::write_png(out + "/" + name + ".png", gs::contact_sheet(images, 6, 4, 320));
      gs::write_png(out + "/" + name + "_first.png", images.front());
      gs::write_png(out + "/" + name + "_test.png", images[images.size() * 3 / 4]);
      gs::write_png(out + "/" + name + "_depth.png", gs::contact_sheet(depths, 6, 4, 320));
      gs::write_png(out + "/" + name + "_points.png", gs::contact_sheet(marked, 6, 4, 320));
      std::printf("%s: %zu surfaces, %zu points, %zu sequences; built in %.2f s; %d renders at %dx%d, %.1f ms each; "
                  "%.0f visible points per image\n",
                  name.c_str(), ds.scene.surfaces().size(), ds.points.size(), ds.sequences.size(), build_s, rendered,
                  width, height, 1e3 * render_s / rendered, static_cast<double>(observations) / rendered);
    }
    std::printf("wrote %s/{street,room}{,_depth,_points,_first,_test}.png\n", out.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "geomloss_synthetic_preview: %s\n", e.what());
    return 1;
  }
}
