"""A self-contained web page that plays a plan in 3-D (``.html``).

The page embeds the plan's glTF scene (:func:`~.scene.scene_glb`, animation included) and
three.js r160 — the copy in this package's ``three/`` folder (MIT licence), pinned, never
fetched — so it opens from a file, offline, in any browser with WebGL. three.js plays the
scene's glTF animation (``AnimationMixer``); the page adds orbit controls, play/pause, a
time slider, playback speeds, and grows the contact traces with the motion.
"""

from __future__ import annotations

import base64
import html
import json
from importlib import resources
from pathlib import Path

from ..trajectory import write_text_atomic
from ._common import _check_suffix
from .scene import scene_glb

PAGE_SUFFIXES = (".html",)
#: The modules of the pinned three.js (r160) that the page imports: name → file.
THREE_MODULES = {
    "three": "three.module.min.js",
    "three/addons/utils/BufferGeometryUtils.js": "BufferGeometryUtils.js",
    "three/addons/loaders/GLTFLoader.js": "GLTFLoader.js",
    "three/addons/controls/OrbitControls.js": "OrbitControls.js",
}


def _module_urls() -> dict[str, str]:
    """The import map: each module as a ``data:`` URL (a page from a file may import no other)."""
    folder = resources.files(__package__) / "three"
    urls = {}
    for name, file in THREE_MODULES.items():
        text = (folder / file).read_text(encoding="utf-8")
        if file == "GLTFLoader.js":  # its one relative import, named as the import map names it
            relative = "from '../utils/BufferGeometryUtils.js'"
            if relative not in text:  # pragma: no cover - the pinned copy has it
                raise RuntimeError("GLTFLoader.js: unexpected imports")
            text = text.replace(relative, "from 'three/addons/utils/BufferGeometryUtils.js'")
        urls[name] = "data:text/javascript;base64," + base64.b64encode(text.encode()).decode()
    return urls


def export_page(task, trajectory, path, *, frames: int = 0, **scene_options) -> Path:
    """Write one HTML file that plays the plan: the scene of :func:`~.scene.export_glb`
    (``frames`` snapshots of the body, none by default: the body moves) and three.js, both
    embedded. When the page is ready its ``<body>`` has ``data-status="ready"`` and
    ``data-duration`` (s) (``data-status="error"`` and ``data-error`` if WebGL or the scene
    failed), for scripted checks."""
    path = _check_suffix(path, PAGE_SUFFIXES, "a web page")
    glb, info = scene_glb(task, trajectory, frames=frames, **scene_options)
    plan = {"glb": base64.b64encode(glb).decode(), **info}
    page = (_PAGE.replace("__TITLE__", html.escape(info["title"]))
            .replace("__IMPORTS__", json.dumps({"imports": _module_urls()}))
            # JSON inside <script>: no "<" at all, so that no text of the trajectory (its status,
            # its title) can end the script or open a comment there.
            .replace("__PLAN__", json.dumps(plan).replace("<", "\\u003c")))
    return write_text_atomic(page, path)


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>__TITLE__</title>
<style>
  html, body { margin: 0; height: 100%; overflow: hidden; font: 13px system-ui, sans-serif; background: #f4f4f2; }
  #view { position: absolute; inset: 0; }
  #title { position: absolute; left: 10px; top: 8px; right: 10px; color: #333; pointer-events: none; }
  #bar { position: absolute; left: 0; right: 0; bottom: 0; display: flex; gap: 10px; align-items: center;
         padding: 6px 10px; background: rgba(255, 255, 255, 0.85); }
  #time { flex: 1; }
  #clock { font-variant-numeric: tabular-nums; min-width: 16em; text-align: right; }
  #message { position: absolute; left: 10px; top: 40px; color: #b00; }
</style>
<script type="importmap">__IMPORTS__</script>
</head>
<body data-status="loading">
<div id="view"></div>
<div id="title">__TITLE__</div>
<div id="message"></div>
<div id="bar">
  <button id="play" title="play / pause (space)">pause</button>
  <input id="time" type="range" min="0" max="1" step="any" value="0" aria-label="time">
  <select id="speed" aria-label="playback speed">
    <option value="1">1×</option><option value="2">2×</option><option value="5">5×</option>
    <option value="10" selected>10×</option><option value="30">30×</option>
  </select>
  <span id="clock"></span>
</div>
<script id="plan" type="application/json">__PLAN__</script>
<script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const plan = JSON.parse(document.getElementById('plan').textContent);
function fail(error) {
  document.body.dataset.status = 'error';
  document.body.dataset.error = String(error && error.message || error);
  document.getElementById('message').textContent = 'Cannot show the plan: ' + document.body.dataset.error;
}
// The rolled length at time t (the keyframes': piecewise linear), and how many trace segments are behind it.
function rolledAt(t) {
  const T = plan.key_t, S = plan.key_s;
  let lo = 0, hi = T.length - 1;
  if (t <= T[0]) return S[0];
  if (t >= T[hi]) return S[hi];
  while (hi - lo > 1) { const mid = (lo + hi) >> 1; if (T[mid] <= t) lo = mid; else hi = mid; }
  return S[lo] + (S[hi] - S[lo]) * (t - T[lo]) / (T[hi] - T[lo]);
}
function segmentsBehind(s) {
  const P = plan.trace_s;
  let lo = 0, hi = P.length;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (P[mid] <= s) lo = mid + 1; else hi = mid; }
  return Math.max(lo - 1, 0);
}
try {
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setSize(view.clientWidth, view.clientHeight);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f4f2);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8a80, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(0.4, 1.0, 0.6);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, view.clientWidth / view.clientHeight, 0.001, 1000);
  const controls = new OrbitControls(camera, renderer.domElement);
  const bytes = Uint8Array.from(atob(plan.glb), c => c.charCodeAt(0));
  new GLTFLoader().parse(bytes.buffer, '', gltf => {
    try {
      scene.add(gltf.scene);
      const box = new THREE.Box3().setFromObject(gltf.scene);
      const centre = box.getCenter(new THREE.Vector3()), size = box.getSize(new THREE.Vector3()).length();
      camera.position.copy(centre).add(new THREE.Vector3(0.35, 0.55, 0.75).multiplyScalar(size));
      camera.near = size / 1000; camera.far = size * 20; camera.updateProjectionMatrix();
      controls.target.copy(centre); controls.update();
      const mixer = new THREE.AnimationMixer(gltf.scene);
      const clip = gltf.animations.find(a => a.name === 'rolling');
      if (!clip) throw new Error('the scene has no animation "rolling"');
      mixer.clipAction(clip).play();
      const traces = ['trace_plane', 'trace_object'].map(n => gltf.scene.getObjectByName(n)).filter(Boolean)
        .map(o => o.isMesh ? o : o.children.find(c => c.isMesh)).filter(Boolean);
      const perSegment = traces.length ? traces[0].geometry.index.count / Math.max(plan.trace_s.length - 1, 1) : 0;
      const slider = document.getElementById('time'), clock = document.getElementById('clock');
      const button = document.getElementById('play'), speed = document.getElementById('speed');
      slider.max = clip.duration;
      let t = 0, playing = true, last = performance.now();
      function show(time) {
        t = Math.min(Math.max(time, 0), clip.duration);
        mixer.setTime(t);
        const s = rolledAt(t), count = segmentsBehind(s) * perSegment;
        for (const m of traces) m.geometry.setDrawRange(0, count);
        slider.value = t;
        clock.textContent = `${t.toFixed(1)} / ${clip.duration.toFixed(1)} s · rolled ${s.toFixed(3)} of ` +
          `${plan.rolled_length.toFixed(3)} m` + (plan.timed ? '' : ' (untimed: 0.1 m/s)');
      }
      button.onclick = () => { playing = !playing; button.textContent = playing ? 'pause' : 'play';
                               if (playing && t >= clip.duration) show(0); };
      window.addEventListener('keydown', e => { if (e.code === 'Space') { e.preventDefault(); button.onclick(); } });
      slider.oninput = () => { playing = false; button.textContent = 'play'; show(Number(slider.value)); };
      window.addEventListener('resize', () => {
        camera.aspect = view.clientWidth / view.clientHeight; camera.updateProjectionMatrix();
        renderer.setSize(view.clientWidth, view.clientHeight);
      });
      renderer.setAnimationLoop(now => {
        if (playing) show(t + (now - last) / 1000 * Number(speed.value));
        if (playing && t >= clip.duration) { playing = false; button.textContent = 'play'; }
        last = now;
        controls.update();
        renderer.render(scene, camera);
      });
      show(0);
      document.body.dataset.duration = clip.duration;
      document.body.dataset.meshes = gltf.scene.getObjectsByProperty('isMesh', true).length;
      document.body.dataset.status = 'ready';
    } catch (error) { fail(error); }
  }, fail);
} catch (error) { fail(error); }
</script>
</body>
</html>
"""
