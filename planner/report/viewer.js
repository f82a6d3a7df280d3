// FlexCast report: the interactive 3D view (three.js r111 from Debian's libjs-three, classic
// scripts so the page works from file://). Reads window.FLEXCAST_SCENE (viewer/scene.js):
// layers in the casting pose (+z up), numbered cuts, the pour hole and vents.
(function () {
  'use strict';
  var host = document.getElementById('viewer');
  var controlsHost = document.getElementById('viewer-controls');
  var data = window.FLEXCAST_SCENE;
  if (!host) return;

  function say(text) {
    host.dataset.state = 'unavailable';
    var p = document.createElement('p');
    p.className = 'warning';
    p.textContent = text;
    host.appendChild(p);
  }
  function webglAvailable() {
    try {
      var probe = document.createElement('canvas');
      return !!(window.WebGLRenderingContext && (probe.getContext('webgl') || probe.getContext('experimental-webgl')));
    } catch (e) {
      return false;
    }
  }
  if (!window.THREE || !THREE.OrbitControls || !data) {
    say('The 3D view could not start: viewer/three.min.js, OrbitControls.js or scene.js is missing.');
    return;
  }
  if (!webglAvailable()) {
    say('This browser has no WebGL, so the 3D view is off; the pictures above show the same model.');
    return;
  }

  var width = host.clientWidth || 800, height = Math.round(width * 0.62);
  var renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width, height);
  renderer.setClearColor(0xf4f4f4);
  host.appendChild(renderer.domElement);

  var scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.45));
  var sun = new THREE.DirectionalLight(0xffffff, 0.7);
  sun.position.set(1, -1.5, 2);
  scene.add(sun);
  var groups = {};
  var box = new THREE.Box3();

  function meshLayer(layer) {
    var geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(layer.positions, 3));
    geometry.setIndex(layer.indices);
    geometry.computeVertexNormals();
    var transparent = layer.opacity < 1;
    var material = new THREE.MeshLambertMaterial({
      color: layer.colour, transparent: transparent, opacity: layer.opacity,
      depthWrite: !transparent, side: THREE.DoubleSide});
    var mesh = new THREE.Mesh(geometry, material);
    if (transparent) mesh.renderOrder = 2;
    geometry.computeBoundingBox();
    box.union(geometry.boundingBox);
    return mesh;
  }

  function label(text, colour) {
    var canvas = document.createElement('canvas');
    canvas.width = 64;
    canvas.height = 64;
    var g = canvas.getContext('2d');
    g.fillStyle = colour;
    g.beginPath();
    g.arc(32, 32, 28, 0, 2 * Math.PI);
    g.fill();
    g.fillStyle = '#ffffff';
    g.font = 'bold 30px sans-serif';
    g.textAlign = 'center';
    g.textBaseline = 'middle';
    g.fillText(text, 32, 34);
    var sprite = new THREE.Sprite(new THREE.SpriteMaterial({map: new THREE.CanvasTexture(canvas), depthTest: false}));
    sprite.renderOrder = 5;
    return sprite;
  }

  data.layers.forEach(function (layer) {
    var group = new THREE.Group();
    group.add(meshLayer(layer));
    groups[layer.name] = {group: group, label: layer.label + ' (' + layer.indices.length / 3 + ' triangles shown' +
      (layer.source_triangles > layer.indices.length / 3 ? ' of ' + layer.source_triangles : '') + ')'};
  });
  var size = box.getSize(new THREE.Vector3()).length() || 1;

  var cuts = new THREE.Group();
  data.cuts.forEach(function (cut) {
    var points = cut.points.map(function (p) { return new THREE.Vector3(p[0], p[1], p[2]); });
    if (points.length < 2) return;
    cuts.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(points),
                            new THREE.LineBasicMaterial({color: 0x0a9a2a, depthTest: false})));
    var tag = label(String(cut.number), '#0a6a20');
    tag.position.copy(points[Math.floor(points.length / 2)]);
    tag.scale.set(size * 0.03, size * 0.03, 1);
    cuts.add(tag);
  });
  groups.cuts = {group: cuts, label: 'Cuts, numbered as in the table (' + data.cuts.length + ')'};

  var openings = new THREE.Group();
  data.markers.forEach(function (m) {
    var colour = m.kind === 'pour' ? '#c81e1e' : '#1e5ac8';
    var p = new THREE.Vector3(m.point[0], m.point[1], m.point[2]);
    var top = Math.max(m.top_z_mm, p.z) + size * 0.08;
    var radius = Math.max(m.diameter_mm / 2, size * 0.004);
    var column = new THREE.Mesh(new THREE.CylinderBufferGeometry(radius, radius, top - p.z, 16),
                                new THREE.MeshLambertMaterial({color: colour}));
    column.rotation.x = Math.PI / 2;
    column.position.set(p.x, p.y, (p.z + top) / 2);
    openings.add(column);
    var tag = label(m.kind === 'pour' ? 'P' : 'V', colour);
    tag.position.set(p.x, p.y, top + size * 0.02);
    tag.scale.set(size * 0.035, size * 0.035, 1);
    openings.add(tag);
  });
  groups.openings = {group: openings,
                     label: 'Pour hole (P, funnel) and vents (V, straws taller than the funnel)'};

  Object.keys(groups).forEach(function (name) {
    scene.add(groups[name].group);
    var row = document.createElement('label');
    var box = document.createElement('input');
    box.type = 'checkbox';
    box.checked = true;
    box.dataset.layer = name;
    box.addEventListener('change', function () {
      groups[name].group.visible = box.checked;
      draw();
    });
    row.appendChild(box);
    row.appendChild(document.createTextNode(' ' + groups[name].label));
    controlsHost.appendChild(row);
  });

  var centre = box.getCenter(new THREE.Vector3());
  var camera = new THREE.PerspectiveCamera(35, width / height, size * 0.01, size * 20);
  camera.up.set(0, 0, 1);
  // The whole scene fills the view: its diagonal over the field of view, from the front right, above.
  camera.position.set(centre.x + size * 0.72, centre.y - size * 1.0, centre.z + size * 0.52);
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();
  function draw() {
    renderer.render(scene, camera);
  }
  controls.addEventListener('change', draw);
  draw();
  host.dataset.state = 'drawn';
})();
