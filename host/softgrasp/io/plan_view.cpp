#include "softgrasp/io/plan_view.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace softgrasp {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Page template: %DATA% is replaced by the JSON scene.
constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>softgrasp plan</title>
<style>body{margin:0;font:14px sans-serif;background:#f4f4f0}#info{position:absolute;left:12px;top:8px;white-space:pre}
canvas{display:block}</style></head><body><div id="info"></div><canvas id="c"></canvas>
<script>
const S = %DATA%;
const cv = document.getElementById('c'), g = cv.getContext('2d');
let yaw = 0.6, pitch = -0.4, zoom = 1, drag = null;
function resize(){ cv.width = innerWidth; cv.height = innerHeight; draw(); }
function rot(p){ const cy=Math.cos(yaw), sy=Math.sin(yaw), cp=Math.cos(pitch), sp=Math.sin(pitch);
  const x = cy*p[0] + sy*p[1], y = -sy*p[0] + cy*p[1], z = p[2];
  return [x, cp*y - sp*z, sp*y + cp*z]; }
function proj(q){ const s = zoom*0.38*Math.min(cv.width, cv.height)/S.extent_m;
  return [cv.width/2 + s*q[0], cv.height/2 - s*q[2], q[1]]; }
function draw(){
  g.clearRect(0,0,cv.width,cv.height);
  const L = [0.4, -0.6, 0.7], items = [];
  for (const t of S.triangles){ const a=rot(S.vertices[t[0]]), b=rot(S.vertices[t[1]]), c=rot(S.vertices[t[2]]);
    const u=[b[0]-a[0],b[1]-a[1],b[2]-a[2]], v=[c[0]-a[0],c[1]-a[1],c[2]-a[2]];
    const n=[v[1]*u[2]-v[2]*u[1], v[2]*u[0]-v[0]*u[2], v[0]*u[1]-v[1]*u[0]], nl=Math.hypot(n[0],n[1],n[2])||1;  // outward (triangles are a, north, east)
    if (n[1]/nl > 0.05) continue;  // back face (viewer looks along +y)
    const sh = Math.max(0.2, (n[0]*L[0]+n[1]*L[1]+n[2]*L[2])/nl);  // outward n, light on the viewer's side
    items.push({d:(a[1]+b[1]+c[1])/3, f:()=>{ const A=proj(a),B=proj(b),C=proj(c);
      g.beginPath(); g.moveTo(A[0],A[1]); g.lineTo(B[0],B[1]); g.lineTo(C[0],C[1]); g.closePath();
      const r=Math.round(200*sh+30), gg=Math.round(120*sh+40), bb=Math.round(60*sh+30);
      g.fillStyle=g.strokeStyle=`rgb(${r},${gg},${bb})`; g.lineWidth=0.6; g.fill(); g.stroke(); }});
  }
  S.contacts.forEach((c, i) => { const p=rot(c.point_m), f=c.force_N.map(x=>x*S.arrow_m_per_N);
    const tail=rot([c.point_m[0]-f[0], c.point_m[1]-f[1], c.point_m[2]-f[2]]);
    items.push({d:Math.min(p[1], tail[1]) - 1e3, f:()=>{ const P=proj(p), T=proj(tail);
      g.strokeStyle='#1040c0'; g.lineWidth=3; g.beginPath(); g.moveTo(T[0],T[1]); g.lineTo(P[0],P[1]); g.stroke();
      const ang=Math.atan2(P[1]-T[1], P[0]-T[0]); g.beginPath(); g.moveTo(P[0],P[1]);
      g.lineTo(P[0]-10*Math.cos(ang-0.4), P[1]-10*Math.sin(ang-0.4)); g.lineTo(P[0]-10*Math.cos(ang+0.4), P[1]-10*Math.sin(ang+0.4));
      g.closePath(); g.fillStyle='#1040c0'; g.fill();
      g.fillStyle='#c01010'; g.beginPath(); g.arc(P[0],P[1],6,0,7); g.fill();
      g.fillStyle='#000'; g.fillText(`${i}: ${c.planned_normal_force_N.toFixed(2)} N`, P[0]+8, P[1]-8); }});
  });
  items.sort((x,y)=>y.d-x.d).forEach(it=>it.f());
}
document.getElementById('info').textContent = S.caption;
cv.onmousedown = e => drag = [e.clientX, e.clientY, yaw, pitch];
onmouseup = () => drag = null;
onmousemove = e => { if (!drag) return; yaw = drag[2] + (e.clientX-drag[0])*0.01; pitch = drag[3] + (e.clientY-drag[1])*0.01; draw(); };
cv.onwheel = e => { zoom *= Math.exp(-e.deltaY*0.001); e.preventDefault(); draw(); };
onresize = resize; resize();
</script></body></html>
)HTML";

}  // namespace

std::string plan_view_html(const PlanSetup& setup, const Plan& plan) {
  const std::shared_ptr<const Surface> surf = object_surface(setup.problem.object);
  const SurfaceTriangles st = surf->triangles();
  nlohmann::json verts = nlohmann::json::array(), tris = nlohmann::json::array();
  for (const auto& v : st.vertices_m) verts.push_back({v.x(), v.y(), v.z()});
  // The page's winding convention is the reverse of SurfaceTriangles' (counter-clockwise outside).
  for (const auto& t : st.triangles) tris.push_back({t[0], t[2], t[1]});
  const GraspEvaluation& ev = plan.evaluation;
  const LoadResult* worst = ev.worst_load >= 0 ? &ev.loads[static_cast<size_t>(ev.worst_load)] : nullptr;
  nlohmann::json cs = nlohmann::json::array();
  double fmax = 1e-9;
  for (size_t i = 0; i < plan.points.size(); ++i) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (worst && worst->feasible) f = worst->contacts[i].f_B_N;
    double planned = 0;
    for (const auto& l : ev.loads) if (l.feasible) planned = std::fmax(planned, l.contacts[i].fn_N);
    fmax = std::fmax(fmax, f.norm());
    cs.push_back({{"point_m", {plan.points[i].p_B_m.x(), plan.points[i].p_B_m.y(), plan.points[i].p_B_m.z()}},
                  {"force_N", {f.x(), f.y(), f.z()}}, {"planned_normal_force_N", planned}});
  }
  const double extent = surf->superquadric() ? surf->superquadric()->semi_axes_m.maxCoeff() : surf->extent_m();
  nlohmann::json scene;
  scene["vertices"] = verts;
  scene["triangles"] = tris;
  scene["contacts"] = cs;
  scene["extent_m"] = extent * 1.6;
  scene["arrow_m_per_N"] = 0.6 * extent / fmax;  // the largest arrow is 0.6 of the object's size
  char cap[400];
  std::snprintf(cap, sizeof cap, "%s: %d contacts, %s, quality %.4g N (worst load %s)\narrows: contact forces of the worst load; drag to rotate, wheel to zoom",
                setup.problem.object.name.c_str(), setup.problem.k, to_string(plan.method), ev.quality,
                worst ? worst->label.c_str() : "-");
  scene["caption"] = cap;
  std::string page = kPage;
  const std::string key = "%DATA%";
  // Inside <script>, "</" could close the element early (a label of the user's): escape it.
  std::string data = scene.dump();
  for (size_t at = data.find("</"); at != std::string::npos; at = data.find("</", at + 3)) data.replace(at, 2, "<\\/");
  page.replace(page.find(key), key.size(), data);
  return page;
}

}  // namespace softgrasp
