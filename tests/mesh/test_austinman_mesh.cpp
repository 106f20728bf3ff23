// Real data: AustinMan at 1 mm. The raw cube faces over every label number exactly 47,274,026 and the
// skin marching-cubes mesh is closed. Fails in CI without ../shared/austinman, skips elsewhere.
#include <catch2/catch_test_macros.hpp>

#include "sonovox/mesh/marching_cubes.h"
#include "sonovox/mesh/voxel_mesh.h"
#include "sonovox/volume/body.h"
#include "test_support.h"

using namespace sonovox;

TEST_CASE("AustinMan 1 mm: 47,274,026 raw cube faces over every label; the skin is watertight", "[austinman]") {
  SVX_REQUIRE_AUSTINMAN(dir, "1mm");
  auto body = load_body(dir);
  REQUIRE(body.ok());
  const auto counts = count_exposed_faces(*body, LayerSelection::all_labels());
  uint64_t total = 0;
  for (uint64_t c : counts) total += c;
  CHECK(total == 47'274'026u);
  auto skin = marching_cubes_cpu(*body, {LayerSelection::skin_only()});
  REQUIRE(skin.ok());
  const MeshStats s = mesh_stats(*skin);
  INFO(s.boundary_edges << " boundary, " << s.nonmanifold_edges << " non-manifold edges of " << s.edges);
  CHECK(s.watertight);
  CHECK(s.triangles > 5'000'000);
}
