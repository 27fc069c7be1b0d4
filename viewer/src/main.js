// main.js: the handsim player. Reads the run embedded in the page (<script id="handsim-data">, written by
// handsim run --view), shows one track (a case of the run) in 3D with orbit and zoom, a time slider and
// play/pause, and under the scene a plot of the frame caption's headline figure with a cursor at the
// current time. Nothing is fetched: the page works from file:// with the network off.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { primitive, resolveFrames } from './scene.js';
import { drawPlot } from './plot.js';

const $ = (id) => document.getElementById(id);

function readData() {
  const el = $('handsim-data');
  if (!el) throw new Error('handsim view: the page has no embedded run (script#handsim-data)');
  return JSON.parse(el.textContent);
}

function makeRenderer(host) {
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(new THREE.Color().setRGB(240 / 255, 242 / 255, 246 / 255, THREE.SRGBColorSpace));   // render.h's
  renderer.sortObjects = true;
  host.appendChild(renderer.domElement);
  return renderer;
}

function start() {
  const data = readData();
  $('title').textContent = data.title || data.scene;
  $('version').textContent = `${data.scene} - ${data.version}`;
  const host = $('scene');
  const renderer = makeRenderer(host);
  const scene = new THREE.Scene();
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(30, 4 / 3, 0.5, 500);
  camera.add(sun);   // the light comes from the eye, as the PNG frames' does
  sun.position.set(0.3, 0.5, 1);
  scene.add(camera);
  const controls = new OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  const bodies = new THREE.Group();
  scene.add(bodies);

  const state = { track: null, frames: [], objects: [], index: 0, playing: false, last: 0, figure: 0 };

  function resize() {
    const w = host.clientWidth, h = host.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }

  function render() { renderer.render(scene, camera); }

  function showFrame(i) {
    const prims = state.frames[i] || [];
    const objs = state.objects;
    for (let k = 0; k < Math.max(prims.length, objs.length); k++) {
      if (objs[k] && objs[k].prim === prims[k]) continue;
      if (objs[k]) {
        bodies.remove(objs[k].obj);
        objs[k].obj.traverse((o) => { if (o.material) o.material.dispose(); });
      }
      objs[k] = prims[k] ? { prim: prims[k], obj: primitive(prims[k]) } : null;
      if (objs[k]) bodies.add(objs[k].obj);
    }
    objs.length = prims.length;
    state.index = i;
    const t = state.track.t[i];
    $('slider').value = String(i);
    $('time').textContent = `t = ${t.toFixed(3)} s`;
    $('caption').textContent = state.track.caption[i] || '';
    drawPlot($('plot'), state.track, state.figure, i);
    render();
  }

  function selectTrack(k) {
    trackSel.value = String(k);
    const tr = data.tracks[k];
    state.track = tr;
    state.frames = resolveFrames(tr);
    $('note').replaceChildren(...(tr.note ? [tr.note, document.createElement('br')] : []));
    for (const o of state.objects) if (o) bodies.remove(o.obj);
    state.objects = [];
    const slider = $('slider');
    slider.max = String(Math.max(0, tr.t.length - 1));
    const c = tr.camera;
    camera.position.set(...c.eye);
    camera.up.set(...c.up);
    camera.fov = c.fovy_deg;
    controls.target.set(...c.target);
    camera.lookAt(controls.target);
    camera.updateProjectionMatrix();
    controls.update();
    const fig = $('figure');
    fig.replaceChildren(...tr.figures.map((f, j) => new Option(`${f.label} (${f.unit})`, String(j))));
    state.figure = 0;
    fig.disabled = tr.figures.length < 2;
    showFrame(0);
  }

  const trackSel = $('track');
  trackSel.replaceChildren(...data.tracks.map((tr, k) => new Option(tr.name, String(k))));
  trackSel.disabled = data.tracks.length < 2;
  trackSel.addEventListener('change', () => { pause(); selectTrack(Number(trackSel.value)); });
  $('figure').addEventListener('change', (e) => { state.figure = Number(e.target.value); showFrame(state.index); });
  $('slider').addEventListener('input', (e) => { pause(); showFrame(Number(e.target.value)); });
  controls.addEventListener('change', render);
  // a GPU reset (a driver's, or a loaded machine's GPU watchdog) loses the context: three.js makes it again
  // on restore, and the frame is drawn again here, else the canvas would stay blank until the next input
  renderer.domElement.addEventListener('webglcontextrestored', () => render());

  // play at the simulated time's own pace (1 s of simulation in 1 s), from the current frame
  function tick(now) {
    if (!state.playing) return;
    const tr = state.track, dt = (now - state.last) / 1000;
    const target = tr.t[state.index] + dt * Number($('speed').value);
    let i = state.index;
    while (i + 1 < tr.t.length && tr.t[i + 1] <= target) i++;
    if (i !== state.index) { state.last = now; showFrame(i); }
    if (i + 1 >= tr.t.length) { pause(); return; }
    requestAnimationFrame(tick);
  }
  function play() {
    if (state.index + 1 >= state.track.t.length) showFrame(0);
    state.playing = true;
    state.last = performance.now();
    $('play').textContent = 'Pause';
    requestAnimationFrame(tick);
  }
  function pause() { state.playing = false; $('play').textContent = 'Play'; }
  $('play').addEventListener('click', () => (state.playing ? pause() : play()));
  $('plot').addEventListener('click', (e) => {   // a click on the plot jumps to that time
    const r = e.target.getBoundingClientRect(), tr = state.track;
    const f = (e.clientX - r.left - 50) / (r.width - 60);
    const t = tr.t[0] + Math.min(1, Math.max(0, f)) * (tr.t[tr.t.length - 1] - tr.t[0]);
    let i = 0;
    while (i + 1 < tr.t.length && tr.t[i + 1] <= t) i++;
    pause();
    showFrame(i);
  });

  window.addEventListener('resize', resize);
  selectTrack(0);
  resize();
  // for scripts and the browser test: the state and a way to set the frame as the slider does
  window.handsimView = {
    data, frameCount: () => state.frames.length, frame: () => state.index,
    setFrame: (i) => { pause(); showFrame(i); }, selectTrack, ready: true,
    // turn the camera about the target by azimuth and elevation (degrees), as a mouse drag does
    orbit: (azimuthDeg, elevationDeg) => {
      const off = camera.position.clone().sub(controls.target);
      const s = new THREE.Spherical().setFromVector3(off);
      s.theta += (azimuthDeg * Math.PI) / 180;
      s.phi = Math.min(Math.PI - 0.01, Math.max(0.01, s.phi - (elevationDeg * Math.PI) / 180));
      camera.position.copy(controls.target).add(new THREE.Vector3().setFromSpherical(s));
      camera.lookAt(controls.target);
      controls.update();
      render();
    },
  };
  document.body.dataset.ready = '1';
}

try {
  start();
} catch (e) {
  const el = document.getElementById('error');
  if (el) el.textContent = String(e && e.message ? e.message : e);
  throw e;
}
