#include <doctest/doctest.h>
#include <cstdio>
#include "synmov/light.h"
#include "synmov/scene/loader.h"
#include "../../light/src/light_internal.h"
using namespace synmov;
TEST_CASE("dbg") {
  Scene s = load_scene("/tmp/sealed.json");
  StaticGeometry st = build_static_geometry(s);
  for (auto& m : st.meshes) {
    glm::vec3 lo(1e9), hi(-1e9);
    for (auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    printf("mesh %s obj %d tris %zu  [%g %g %g]-[%g %g %g]\n", m.name.c_str(), m.object_id, m.indices.size()/3, lo.x,lo.y,lo.z,hi.x,hi.y,hi.z);
  }
  BakeOptions o;
  auto L = light_detail::build_chart_layout(st, o.texel_size);
  StaticGeometry g = bake_static_light(s, st, o);
  for (size_t c = 0; c < g.charts.size(); ++c) {
    auto& m = g.meshes[c]; auto& f = L.frames[c]; auto& ch = g.charts[c];
    glm::vec3 lo(1e9), hi(-1e9);
    for (auto& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    int nv=0, ni=0;
    for (size_t k=0;k<ch.visible.size();++k){ nv+=ch.visible[k]!=0; ni+=ch.indirect[k]!=glm::vec3(0);}
    printf("chart %zu %s obj %d n=(%g %g %g) %dx%d tris %zu [%g %g %g]-[%g %g %g] vis %d ind %d\n", c, m.name.c_str(), m.object_id, f.n.x,f.n.y,f.n.z, ch.width, ch.height, f.triangles.size(), lo.x,lo.y,lo.z,hi.x,hi.y,hi.z, nv, ni);
  }
}
