#include "detail/report_view.h"

#include <cmath>
#include <cstdlib>
#include <system_error>

#include <nlohmann/json.hpp>

namespace citylod::scheduler::detail
{
namespace
{

using Json = nlohmann::json;

// The viewer: the chosen building's input (the "before", when its data has it and it is under
// the face cap) and every LOD side by side, left to right from the input over the finest to the
// coarsest LOD (the "after"), faces coloured by the semantic rule of docs/outputs.md
// (roof red, wall light grey, downward dark grey) from their normal. Renders on demand only, with
// preserveDrawingBuffer so a screenshot of the page shows the last frame.
constexpr const char* kViewer = R"JS(
(function(){
  var canvas = document.getElementById('view');
  var info = document.getElementById('view-info');
  var chooser = document.getElementById('view-building');
  var data = {}, files = window.citylodViewFiles || {};
  (window.citylodViewEarly || []).forEach(function(e){ data[e[0]] = e[1]; });
  window.citylodView = {add: function(id, d){ data[id] = d; if (pending === id) show(id); }};
  if (typeof THREE === 'undefined') { info.textContent = 'three.js is missing: no 3D view'; return; }
  var renderer;
  try { renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true}); }
  catch (e) { info.textContent = 'no WebGL: ' + e; return; }
  renderer.setClearColor(0xf4f4f4);
  var scene = new THREE.Scene();
  var camera = new THREE.PerspectiveCamera(35, canvas.width / canvas.height, 0.1, 1e6);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x777777, 0.6));
  var sun = new THREE.DirectionalLight(0xffffff, 0.4);
  sun.position.set(-0.5, -1, 1.6);
  scene.add(sun);
  var controls = new THREE.OrbitControls(camera, canvas);
  controls.addEventListener('change', draw);
  var group = null, pending = null;
  function draw(){ renderer.render(scene, camera); }
  function colour(nz){
    var wall = Math.sin(10 * Math.PI / 180);
    if (nz > wall) return [0.78, 0.30, 0.24];
    if (nz < -wall) return [0.35, 0.35, 0.38];
    return [0.86, 0.85, 0.82];
  }
  function geometry(lod){
    var p = lod.points, f = lod.faces, n = f.length / 3, s = lod.scale || 1;
    var pos = new Float32Array(9 * n), col = new Float32Array(9 * n);
    for (var t = 0; t < n; ++t){
      var a = 3 * f[3*t], b = 3 * f[3*t+1], c = 3 * f[3*t+2];
      var ux = p[b]-p[a], uy = p[b+1]-p[a+1], uz = p[b+2]-p[a+2];
      var vx = p[c]-p[a], vy = p[c+1]-p[a+1], vz = p[c+2]-p[a+2];
      var nx = uy*vz-uz*vy, ny = uz*vx-ux*vz, nz = ux*vy-uy*vx;
      var len = Math.sqrt(nx*nx + ny*ny + nz*nz) || 1;
      var rgb = colour(nz / len), corners = [a, b, c];
      for (var k = 0; k < 3; ++k){
        for (var i = 0; i < 3; ++i){ pos[9*t+3*k+i] = s * p[corners[k]+i]; col[9*t+3*k+i] = rgb[i]; }
      }
    }
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    g.computeVertexNormals();
    g.computeBoundingBox();
    return g;
  }
  function show(id){
    pending = id;
    var d = data[id];
    if (!d){
      if (!files[id]) { info.textContent = id + ': no view data'; return; }
      info.textContent = 'loading ' + id + ' ...';
      var s = document.createElement('script');
      s.src = files[id];
      s.onerror = function(){ info.textContent = files[id] + ': cannot be loaded'; };
      document.body.appendChild(s);
      return;
    }
    if (group) scene.remove(group);
    group = new THREE.Group();
    var x = 0, box = new THREE.Box3(), labels = [], parts = [], input = d.input;
    if (input) {
      labels.push('input: ' + input.face_count + ' faces' + (input.omitted ? ' (not drawn: ' + input.omitted + ')' : ''));
      if (!input.omitted) parts.push(input);
    }
    d.lods.forEach(function(lod, k){
      labels.push('LOD ' + k + ': ' + lod.faces.length / 3 + ' faces');
      parts.push(lod);
    });
    parts.forEach(function(part){
      var g = geometry(part), b = g.boundingBox, w = b.max.x - b.min.x;
      var mesh = new THREE.Mesh(g, new THREE.MeshLambertMaterial({vertexColors: THREE.VertexColors, side: THREE.DoubleSide}));
      mesh.position.x = x - b.min.x;
      group.add(mesh);
      box.expandByObject(mesh);
      x += w + Math.max(2, 0.25 * w);
    });
    scene.add(group);
    box.setFromObject(group);
    var centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3());
    var r = 0.5 * Math.max(size.x, size.y, size.z, 1);
    camera.position.set(centre.x - 0.9 * r, centre.y - 2.6 * r, centre.z + 1.5 * r);
    controls.target.copy(centre);
    controls.update();
    info.textContent = id + ' (left to right: ' + (input ? 'input, then ' : '') + 'finest to coarsest LOD) ' + labels.join(', ');
    chooser.value = id;
    draw();
  }
  window.citylodShow = show;
  chooser.addEventListener('change', function(){ show(chooser.value); });
  // report.html#view-only or #view-only=<id>: the canvas alone at the page's top left, for
  // screenshots (citylod render, tests).
  var hash = decodeURIComponent(location.hash || '');
  if (hash.indexOf('#view-only') === 0) {
    document.body.className += ' view-only';
    var wanted = hash.substring('#view-only='.length);
    if (hash.charAt(10) === '=' && wanted) { show(wanted); return; }
  }
  if (chooser.options.length > 0) show(chooser.options[0].value);
})();
)JS";

// JSON text safe inside a <script> element ("</script>" cannot end it).
std::string script_json(const Json& value)
{
    std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
    std::string out;
    for (const char c : text)
    {
        if (c == '<')
        {
            out += "\\u003c";
        }
        else
        {
            out.push_back(c);
        }
    }
    return out;
}

}  // namespace

std::string escape_html(std::string_view text)
{
    std::string out;
    out.reserve(text.size());
    for (const char c : text)
    {
        switch (c)
        {
            case '&':
                out += "&amp;";
                break;
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '"':
                out += "&quot;";
                break;
            case '\'':
                out += "&#39;";
                break;
            default:
                out.push_back(c);
        }
    }
    return out;
}

Result<std::vector<std::string>> vendor_three(const std::filesystem::path& dir)
{
    const char* env = std::getenv("CITYLOD_THREE_DIR");
    const std::filesystem::path source =
        env != nullptr && *env != '\0' ? env : "/usr/share/javascript/three";
    const std::filesystem::path files[] = {source / "three.min.js",
                                           source / "examples/js/controls/OrbitControls.js",
                                           "/usr/share/doc/libjs-three/copyright"};
    const char* names[] = {kThreeScripts[0], kThreeScripts[1], "three.copyright.txt"};
    std::error_code error;
    std::filesystem::create_directories(dir, error);
    if (error)
    {
        return Status::error(Errc::io_error,
                             dir.string() + ": cannot create the folder: " + error.message());
    }
    std::vector<std::string> copied;
    for (std::size_t i = 0; i < 3; ++i)
    {
        if (!std::filesystem::is_regular_file(files[i], error))
        {
            if (i == 2)
            {
                continue;  // the licence file is Debian's; other sources carry their own
            }
            return Status::error(Errc::io_error,
                                 files[i].string() +
                                     ": three.js not found (install libjs-three, or set "
                                     "CITYLOD_THREE_DIR to a three.js r111+ folder with a UMD "
                                     "build and examples/js)");
        }
        const std::filesystem::path target = dir / names[i];
        const std::filesystem::path temporary = dir / (std::string(names[i]) + ".tmp");
        std::filesystem::copy_file(files[i], temporary,
                                   std::filesystem::copy_options::overwrite_existing, error);
        if (!error)
        {
            std::filesystem::rename(temporary, target, error);
        }
        if (error)
        {
            std::filesystem::remove(temporary, error);
            return Status::error(Errc::io_error, target.string() + ": cannot copy " +
                                                     files[i].string() + ": " + error.message());
        }
        copied.emplace_back(names[i]);
    }
    return copied;
}

std::string view_data_script(const std::string& id, std::span<const Mesh* const> lods,
                             const InputView* input, const Vec3d& frame)
{
    Json out_lods = Json::array();
    for (const Mesh* mesh : lods)
    {
        // origin - frame first: zero for LODs stored in the frame, so their points pass unchanged.
        const Vec3d shift = mesh_origin(*mesh) - frame;
        Json points = Json::array();
        for (const auto v : mesh->vertices())
        {
            const Vec3d p = mesh->point(v) + shift;
            for (int axis = 0; axis < 3; ++axis)
            {
                const double rounded = std::round(p[axis] * 1000.0) / 1000.0;
                points.push_back(rounded == 0.0 ? 0.0 : rounded);
            }
        }
        Json faces = Json::array();
        for (const auto f : mesh->faces())
        {
            for (const auto v : mesh->fv_range(f))
            {
                faces.push_back(v.idx());
            }
        }
        out_lods.push_back({{"points", std::move(points)}, {"faces", std::move(faces)}});
    }
    Json data = {{"lods", std::move(out_lods)}};
    if (input != nullptr)
    {
        data["input"] = {{"vertex_count", input->vertex_count},
                         {"face_count", input->face_count},
                         {"omitted", input->omitted.empty() ? Json() : Json(input->omitted)},
                         {"scale", 0.001},
                         {"points", input->points_mm},
                         {"faces", input->faces}};
    }
    return "citylodView.add(" + script_json(id) + "," + script_json(data) + ");\n";
}

std::string view_section_html(std::span<const ViewEntry> entries, const std::string& assets,
                              int width, int height)
{
    std::string html =
        "<style>body.view-only{margin:0;overflow:hidden}body.view-only>*:not(#view)"
        "{display:none!important}body.view-only #view{border:0!important;display:block}"
        "</style>\n<h2 id=\"view-title\">3D view</h2>\n<p class=\"note\">Drag to turn, "
        "scroll to zoom, right-drag to pan. Roofs red, walls light, downward "
        "faces dark.</p>\n<p><select id=\"view-building\">";
    Json files = Json::object();
    for (const ViewEntry& entry : entries)
    {
        html += "<option value=\"" + escape_html(entry.id) + "\">" + escape_html(entry.id) +
                "</option>";
        files[entry.id] = entry.script;
    }
    html +=
        "</select> <span id=\"view-info\"></span></p>\n"
        "<canvas id=\"view\" width=\"" +
        std::to_string(width) + "\" height=\"" + std::to_string(height) +
        "\" "
        "style=\"border:1px solid #ccc;max-width:100%\"></canvas>\n";
    html += "<script>window.citylodViewFiles=" + script_json(files) + ";</script>\n";
    for (const char* script : kThreeScripts)
    {
        html += "<script src=\"" + escape_html(assets + "/" + script) + "\"></script>\n";
    }
    // The first building's data loads with the page, so a page opened once (or screenshot by a
    // headless browser) shows a building without waiting for a later script.
    html +=
        "<script>window.citylodView={add:function(id,d){(window.citylodViewEarly=window."
        "citylodViewEarly||[]).push([id,d]);}};</script>\n";
    if (!entries.empty())
    {
        html += "<script src=\"" + escape_html(entries.front().script) + "\"></script>\n";
    }
    html += "<script>";
    html += kViewer;
    html += "</script>\n";
    return html;
}

}  // namespace citylod::scheduler::detail
