#pragma once
// `softgrasp plan --view FILE.html`: a self-contained HTML page (no network, no libraries) that
// explains the grasp in 3D: the object's surface with its exclusion zones shaded, the axes and
// a scale bar in mm, per contact the fingertip (a sphere of its radius, centred at the contact
// plus radius times the outward normal; a disc for a flat pad) and its friction cone (half-angle
// atan(mu), outside the surface), and the contact forces of a load chosen in a selector (the
// worst preselected; held or slipped per load when the hold prediction ran) with per contact fn
// and friction use. Drag to rotate, wheel to zoom. The page template is io/plan_view_page.hpp.

#include <string>

#include "softgrasp/io/plan_input.hpp"

namespace softgrasp {

std::string plan_view_html(const PlanSetup& setup, const Plan& plan);

}  // namespace softgrasp
