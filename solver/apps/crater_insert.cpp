// crater-insert: a scene's random insertion, before anything falls, as a prepared-bed file.
//   crater-insert --spec SCENE.json --out INSERTION.h5
// The grains of bed preparation's first step (random_insertion.hpp: the same seed gives the same
// grains, positions and order), at rest and without contacts, in the prepared-bed format
// (io/bed_file.hpp). For benchmarks that settle the very same grains in another code
// (deploy/bench/bed_time.py converts it to LAMMPS with deploy/bench/bed_to_lammps.py).
#include <cstdio>
#include <exception>
#include <string>

#include "command_line.hpp"
#include "crater/io/bed_file.hpp"
#include "crater/random_insertion.hpp"
#include "crater/run_plan.hpp"
#include "crater/spec/spec_adapter.hpp"

int main(int argc, char** argv) {
  std::string spec, out;
  crater::apps::CommandLine cli(
      "crater-insert", "--spec SCENE.json --out INSERTION.h5",
      "Writes the scene's random insertion (bed preparation's first step, before anything\n"
      "falls) as a prepared-bed file.\n"
      "  --spec SCENE.json    the scene\n"
      "  --out INSERTION.h5   the file to write\n"
      "  --help, -h           this text;  --version  the version\n"
      "exit codes: 0 done, 1 failure (a bad spec, an unwritable file), 2 bad arguments\n");
  cli.value("--spec", &spec);
  cli.value("--out", &out);
  if (const auto code = cli.parse(argc, argv)) return *code;
  if (spec.empty() || out.empty()) return cli.usage_error("--spec and --out are required");
  try {
    // The scene as run (model reductions applied), as crater-solve inserts it.
    const crater::SceneConfig scene = crater::resolve(crater::load_scene_file(spec)).scene;
    crater::PreparedBed bed;
    bed.grains = crater::insert_random_grains(scene);
    bed.container = scene.container;
    bed.packing_fraction = scene.bed.insertion_packing_fraction;
    bed.inserted_grains = static_cast<std::int64_t>(bed.grains.size());
    bed.grain_youngs_modulus = scene.grain_material.youngs_modulus;
    bed.contact_law = scene.contact_law;
    crater::io::save_prepared_bed(out, bed);
    std::printf("crater-insert: %lld grains in a column %.4f m high -> %s\n",
                static_cast<long long>(bed.inserted_grains), crater::insertion_height(scene),
                out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "crater-insert: %s\n", e.what());
    return 1;
  }
  return 0;
}
