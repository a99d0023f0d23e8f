#include "figure.hpp"

namespace hallucinate::planner {

namespace {

using cli::svg::number;

// One panel: the grid (white free, black obstacle, grey unknown, pink inflated), the scene's table
// outlines for reference, the path in blue, the robot and the goal.
std::string panel(const Figure& fig, const Planned& p, const std::string& title, double ox, double oy, double scale) {
  const Grid& g = p.grid;
  auto X = [&](double wx) { return ox + (wx - g.x0) * scale; };
  auto Y = [&](double wy) { return oy + (g.y0 + g.height * g.cell - wy) * scale; };  // SVG y grows downward
  std::string s = "<text x=\"" + number(ox) + "\" y=\"" + number(oy - 10) + "\" font-size=\"15\">" +
                  cli::svg::escape(title) + "</text>\n";
  s += "<rect x=\"" + number(ox) + "\" y=\"" + number(oy) + "\" width=\"" + number(g.width * g.cell * scale) +
       "\" height=\"" + number(g.height * g.cell * scale) + "\" fill=\"#9e9e9e\"/>\n";
  // Runs of equal cells per row: a few hundred rectangles instead of tens of thousands.
  for (int j = 0; j < g.height; ++j) {
    int i = 0;
    while (i < g.width) {
      const Cell c = g.cells[g.at(i, j)];
      const bool inf = g.inflated[g.at(i, j)] != 0;
      int e = i + 1;
      while (e < g.width && g.cells[g.at(e, j)] == c && (g.inflated[g.at(e, j)] != 0) == inf) ++e;
      const char* fill = c == Cell::occupied ? "#000000" : c == Cell::free ? (inf ? "#f4b6b6" : "#ffffff") : nullptr;
      if (fill)
        s += "<rect x=\"" + number(X(g.x0 + i * g.cell)) + "\" y=\"" + number(Y(g.y0 + (j + 1) * g.cell)) +
             "\" width=\"" + number((e - i) * g.cell * scale + 0.3) + "\" height=\"" + number(g.cell * scale + 0.3) +
             "\" fill=\"" + fill + "\"/>\n";
      i = e;
    }
  }
  for (const sim::Part& part : fig.scene.parts) {
    if (fig.scene.objects[part.object].family != sim::Family::table || part.footprint.kind != sim::Footprint::Kind::polygon)
      continue;
    std::string pts;
    for (std::size_t k = 0; k < part.footprint.vertex_count; ++k)
      pts += (k ? " " : "") + number(X(part.footprint.vertices[k].x)) + "," + number(Y(part.footprint.vertices[k].y));
    s += "<polygon points=\"" + pts + "\" fill=\"none\" stroke=\"#e07b00\" stroke-width=\"1.5\" stroke-dasharray=\"4,2\"/>\n";
  }
  std::string pts;
  for (const Vec2& q : p.path.points) pts += (pts.empty() ? "" : " ") + number(X(q.x)) + "," + number(Y(q.y));
  if (!pts.empty())
    s += "<polyline points=\"" + pts + "\" fill=\"none\" stroke=\"#1f4fd6\" stroke-width=\"3\"/>\n";
  const sim::Pose2D r = *fig.scene.robot;
  s += "<circle cx=\"" + number(X(r.x)) + "\" cy=\"" + number(Y(r.y)) + "\" r=\"" + number(0.3 * scale) +
       "\" fill=\"none\" stroke=\"#1f4fd6\" stroke-width=\"2\"/>\n";
  const Vec2 goal = *fig.scene.goal;
  s += "<path d=\"M" + number(X(goal.x) - 7) + "," + number(Y(goal.y) - 7) + " L" + number(X(goal.x) + 7) + "," +
       number(Y(goal.y) + 7) + " M" + number(X(goal.x) - 7) + "," + number(Y(goal.y) + 7) + " L" +
       number(X(goal.x) + 7) + "," + number(Y(goal.y) - 7) + "\" stroke=\"#1f4fd6\" stroke-width=\"3\"/>\n";
  char caption[160];
  const bool through = crosses(fig.scene, p.path, sim::Family::table);
  std::snprintf(caption, sizeof caption, "%s, %.1f m%s", p.path.reaches_goal ? "path to the goal" : "goal unreachable: stops",
                p.path.length, through ? ", THROUGH THE TABLE" : ", clear of the table");
  s += "<text x=\"" + number(ox) + "\" y=\"" + number(oy + g.height * g.cell * scale + 20) + "\">" + caption + "</text>\n";
  return s;
}

}  // namespace

std::string figure_svg(const Figure& fig, const std::string& model_name) {
  const Grid& g = fig.from_raw.grid;
  const double scale = 520.0 / (g.width * g.cell);
  const double w = g.width * g.cell * scale, h = g.height * g.cell * scale;
  const double gap = 40, top = 60;
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + number(2 * w + 3 * gap) + "\" height=\"" +
                  number(h + top + 70) + "\" font-family=\"sans-serif\" font-size=\"12\" shape-rendering=\"crispEdges\">\n" +
                  "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  s += panel(fig, fig.from_raw, "planned on the raw laser scan", gap, top, scale);
  s += panel(fig, fig.from_hallucinated, "planned on the hallucinated scan (" + model_name + ")", 2 * gap + w, top, scale);
  s += "<text x=\"" + number(gap) + "\" y=\"" + number(top + h + 50) +
       "\" fill=\"#555555\">white: seen free, black: obstacle, pink: within the robot radius (0.3 m), grey: unknown; "
       "orange dashes: the table top's footprint; blue: robot, A* path, goal</text>\n</svg>\n";
  return s;
}

}  // namespace hallucinate::planner
