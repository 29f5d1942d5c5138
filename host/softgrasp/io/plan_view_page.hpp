#pragma once
// The page of `softgrasp plan --view` (io/plan_view.cpp fills %DATA% with the scene JSON).
// Self-contained: no network, no libraries. A small canvas renderer (orthographic, painter's
// algorithm, Lambert shading) draws the object's mesh (exclusion zones shaded blue), the axes
// (x red, y green, z blue) with a scale bar in mm, per contact the fingertip as a shaded sphere
// of its radius (a disc for a flat pad), the friction cone outside the surface (apex at the
// contact, half-angle atan(mu)) and the force of the selected load as an arrow. The selector
// lists every load (held or slipped when the hold prediction ran); the table under it gives
// per contact fn and friction use |f_t|/(mu fn) of that load.
//
// The outcome is written into <div id="status">: "ok pixels=N of M" after each draw (N: the
// canvas pixels drawn on), "error: ..." on any script error. tests/host/io/test_plan_view reads
// it back from headless Chromium.

namespace softgrasp::plan_view_detail {

constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>softgrasp plan</title>
<style>body{margin:0;font:14px sans-serif;background:#f4f4f0}
#info{position:absolute;left:12px;top:8px;background:rgba(244,244,240,0.85);padding:4px}
#caption{white-space:pre}#table{font:12px monospace;white-space:pre}#status{position:absolute;right:8px;bottom:4px;font:10px monospace;color:#888}
canvas{display:block}option.held{color:#107010}option.slipped{color:#b01010}</style></head><body>
<div id="info"><div id="caption"></div><label>load <select id="load"></select></label><div id="table"></div></div>
<div id="status">pending</div><canvas id="c"></canvas>
<script>
window.onerror = function(msg, src, line){ document.getElementById('status').textContent = 'error: ' + msg + ' (line ' + line + ')'; };
</script>
<script>
const S = %DATA%;
const cv = document.getElementById('c'), g = cv.getContext('2d');
let yaw = 0.6, pitch = -0.4, zoom = 1, drag = null, cur = S.worst_load >= 0 ? S.worst_load : 0;
const dot = (a,b) => a[0]*b[0]+a[1]*b[1]+a[2]*b[2];
const add = (a,b,s) => [a[0]+s*b[0], a[1]+s*b[1], a[2]+s*b[2]];
const cross = (a,b) => [a[1]*b[2]-a[2]*b[1], a[2]*b[0]-a[0]*b[2], a[0]*b[1]-a[1]*b[0]];
const unit = a => { const l = Math.hypot(a[0],a[1],a[2]) || 1; return [a[0]/l, a[1]/l, a[2]/l]; };
function basis(n){ const t = unit(cross(n, Math.abs(n[0]) < 0.9 ? [1,0,0] : [0,1,0])); return [t, cross(n, t)]; }
function resize(){ cv.width = innerWidth; cv.height = innerHeight; draw(); }
function rot(p){ const cy=Math.cos(yaw), sy=Math.sin(yaw), cp=Math.cos(pitch), sp=Math.sin(pitch);
  const x = cy*p[0] + sy*p[1], y = -sy*p[0] + cy*p[1], z = p[2];
  return [x, cp*y - sp*z, sp*y + cp*z]; }
function scale(){ return zoom*0.38*Math.min(cv.width, cv.height)/S.extent_m; }
function proj(q){ const s = scale(); return [cv.width/2 + s*q[0], 0.56*cv.height - s*q[2], q[1]]; }  // below the caption
const L = unit([0.4, -0.6, 0.7]);  // light, on the viewer's side (the viewer looks along +y)
function poly(pts, fill, stroke){ const P = pts.map(proj); g.beginPath(); g.moveTo(P[0][0],P[0][1]);
  for (let i = 1; i < P.length; ++i) g.lineTo(P[i][0],P[i][1]); g.closePath();
  g.fillStyle = fill; g.fill(); if (stroke){ g.strokeStyle = stroke; g.lineWidth = 0.6; g.stroke(); } }
function zoneOf(n0){ for (let z = 0; z < S.exclusions.length; ++z)
  if (dot(n0, S.exclusions[z].axis) >= Math.cos(S.exclusions[z].half_angle_rad)) return z; return -1; }
const zones = S.triangles.map(t => { const a=S.vertices[t[0]], b=S.vertices[t[1]], c=S.vertices[t[2]];
  const u=[b[0]-a[0],b[1]-a[1],b[2]-a[2]], v=[c[0]-a[0],c[1]-a[1],c[2]-a[2]]; return zoneOf(unit(cross(v, u))); });
function meshItems(items){
  S.triangles.forEach((t, k) => { const a=rot(S.vertices[t[0]]), b=rot(S.vertices[t[1]]), c=rot(S.vertices[t[2]]);
    const u=[b[0]-a[0],b[1]-a[1],b[2]-a[2]], v=[c[0]-a[0],c[1]-a[1],c[2]-a[2]];
    const n = unit(cross(v, u));  // outward (triangles are a, north, east)
    if (n[1] > 0.05) return;  // back face
    const sh = Math.max(0.2, dot(n, L));
    const col = zones[k] >= 0 ? `rgb(${Math.round(70*sh+20)},${Math.round(110*sh+40)},${Math.round(200*sh+40)})`
                              : `rgb(${Math.round(200*sh+30)},${Math.round(120*sh+40)},${Math.round(60*sh+30)})`;
    items.push({d:(a[1]+b[1]+c[1])/3, f:()=>poly([a,b,c], col, col)});
  });
}
function segItems(items, p, q, color, width, n){  // a 3D segment in n depth-sorted pieces
  for (let i = 0; i < n; ++i){ const a = rot(add(p, [q[0]-p[0],q[1]-p[1],q[2]-p[2]], i/n)), b = rot(add(p, [q[0]-p[0],q[1]-p[1],q[2]-p[2]], (i+1)/n));
    items.push({d:(a[1]+b[1])/2, f:()=>{ const A=proj(a), B=proj(b); g.strokeStyle=color; g.lineWidth=width;
      g.beginPath(); g.moveTo(A[0],A[1]); g.lineTo(B[0],B[1]); g.stroke(); }}); }
}
function axisItems(items){
  const len = S.axis_length_m, names = ['x','y','z'], cols = ['#d01010','#10a010','#1030e0'];
  for (let i = 0; i < 3; ++i){ const e = [0,0,0]; e[i] = len; segItems(items, [0,0,0], e, cols[i], 2, 12);
    const q = rot(e); items.push({d:q[1], f:()=>{ const Q=proj(q); g.fillStyle=cols[i]; g.font='bold 14px sans-serif'; g.fillText(names[i], Q[0]+4, Q[1]-4); }}); }
}
function coneItems(items, c){  // translucent cone outside the surface, apex at the contact
  const h = S.cone_height_m, r = h*Math.tan(c.cone_half_angle_rad), [t, o] = basis(c.normal), N = 24, rim = [];
  for (let i = 0; i < N; ++i){ const a = 2*Math.PI*i/N; rim.push(add(add(add(c.point_m, c.normal, h), t, r*Math.cos(a)), o, r*Math.sin(a))); }
  const A = rot(c.point_m);
  for (let i = 0; i < N; ++i){ const p = rot(rim[i]), q = rot(rim[(i+1)%N]);
    items.push({d:(A[1]+p[1]+q[1])/3, f:()=>poly([A,p,q], 'rgba(255,200,0,0.18)', null)}); }
  for (let i = 0; i < N; ++i) segItems(items, rim[i], rim[(i+1)%N], 'rgba(160,110,0,0.6)', 1, 1);
}
function tipItems(items, c){
  if (S.tip_radius_m){ const C = rot(c.tip_center_m);
    items.push({d:C[1], f:()=>{ const P = proj(C), R = scale()*S.tip_radius_m;
      const gr = g.createRadialGradient(P[0]-0.35*R, P[1]-0.35*R, 0.1*R, P[0], P[1], R);
      gr.addColorStop(0, 'rgba(240,240,255,0.65)'); gr.addColorStop(1, 'rgba(70,80,120,0.65)');
      g.fillStyle = gr; g.beginPath(); g.arc(P[0], P[1], R, 0, 2*Math.PI); g.fill(); }});
  } else {  // a flat pad: a small disc on the surface
    const [t, o] = basis(c.normal), pts = [];
    for (let i = 0; i < 24; ++i){ const a = 2*Math.PI*i/24; pts.push(rot(c.point_m.map((x, j) => x + 0.0005*c.normal[j] + S.disc_radius_m*(Math.cos(a)*t[j] + Math.sin(a)*o[j])))); }
    const C = rot(c.point_m); items.push({d:C[1] - 1e-4, f:()=>poly(pts, 'rgba(70,80,120,0.9)', '#223')});
  }
}
function arrowItems(items, c, i, f){
  const p = rot(c.point_m), fa = f.map(x=>x*S.arrow_m_per_N), tail = rot([c.point_m[0]-fa[0], c.point_m[1]-fa[1], c.point_m[2]-fa[2]]);
  items.push({d:Math.min(p[1], tail[1]) - 1e3, f:()=>{ const P=proj(p), T=proj(tail);
    g.strokeStyle='#1040c0'; g.lineWidth=3; g.beginPath(); g.moveTo(T[0],T[1]); g.lineTo(P[0],P[1]); g.stroke();
    const ang=Math.atan2(P[1]-T[1], P[0]-T[0]); g.beginPath(); g.moveTo(P[0],P[1]);
    g.lineTo(P[0]-10*Math.cos(ang-0.4), P[1]-10*Math.sin(ang-0.4)); g.lineTo(P[0]-10*Math.cos(ang+0.4), P[1]-10*Math.sin(ang+0.4));
    g.closePath(); g.fillStyle='#1040c0'; g.fill();
    g.fillStyle='#c01010'; g.beginPath(); g.arc(P[0],P[1],4,0,7); g.fill();
    g.fillStyle='#000'; g.font='13px sans-serif'; g.fillText(`${i}`, P[0]+8, P[1]-8); }});
}
function scaleBar(){  // a round length of about a sixth of the view's width
  const s = scale(), want = cv.width/6/s*1000, p10 = Math.pow(10, Math.floor(Math.log10(want)));
  const mm = [1,2,5,10].map(m=>m*p10).filter(m=>m<=want).pop() || p10, px = mm/1000*s, x = 20, y = cv.height - 24;
  g.strokeStyle = g.fillStyle = '#000'; g.lineWidth = 2; g.beginPath(); g.moveTo(x, y-5); g.lineTo(x, y); g.lineTo(x+px, y); g.lineTo(x+px, y-5); g.stroke();
  g.font = '13px sans-serif'; g.fillText(`${mm} mm`, x + px/2 - 14, y - 8);
}
function table(){
  const ld = S.loads[cur]; let s = `${ld.label}: ${ld.feasible ? 'resisted' : 'NOT resisted (' + ld.reason + ')'}`;
  if (ld.held !== null) s += `; hold: ${ld.held ? 'held' : 'slipped'}`;
  s += '\ncontact   fn [N]   friction use |f_t|/(mu fn)' + (ld.held !== null ? '   at setpoints: fn [N], use' : '');
  ld.contacts.forEach((c, i) => { s += `\n${String(i).padStart(7)} ${c.fn_N.toFixed(3).padStart(8)}   ${c.friction_use.toFixed(3).padStart(8)}`;
    if (c.hold_fn_N !== undefined) s += `                     ${c.hold_fn_N.toFixed(3).padStart(8)}, ${c.hold_friction_use.toFixed(3)}`; });
  document.getElementById('table').textContent = s;
}
function draw(){
  g.clearRect(0,0,cv.width,cv.height);
  const items = [], ld = S.loads[cur];
  meshItems(items); axisItems(items);
  S.contacts.forEach((c, i) => { coneItems(items, c); tipItems(items, c); if (ld) arrowItems(items, c, i, ld.contacts[i].f_N); });
  items.sort((x,y)=>y.d-x.d).forEach(it=>it.f());
  scaleBar();
  let n = 0; const px = g.getImageData(0, 0, cv.width, cv.height).data;
  for (let i = 3; i < px.length; i += 4) if (px[i] > 0) ++n;
  document.getElementById('status').textContent = `ok pixels=${n} of ${cv.width*cv.height}`;
}
document.getElementById('caption').textContent = S.caption;
const sel = document.getElementById('load');
S.loads.forEach((ld, j) => { const o = document.createElement('option'); o.value = j;
  o.textContent = `${ld.label}${j === S.worst_load ? ' (worst)' : ''}${ld.held === null ? '' : ld.held ? ' - held' : ' - SLIPPED'}`;
  if (ld.held !== null) o.className = ld.held ? 'held' : 'slipped'; sel.appendChild(o); });
sel.value = cur; sel.onchange = () => { cur = +sel.value; table(); draw(); };
table();
cv.onmousedown = e => drag = [e.clientX, e.clientY, yaw, pitch];
onmouseup = () => drag = null;
onmousemove = e => { if (!drag) return; yaw = drag[2] + (e.clientX-drag[0])*0.01; pitch = drag[3] + (e.clientY-drag[1])*0.01; draw(); };
cv.onwheel = e => { zoom *= Math.exp(-e.deltaY*0.001); e.preventDefault(); draw(); };
onresize = resize; resize();
</script></body></html>
)HTML";

}  // namespace softgrasp::plan_view_detail
