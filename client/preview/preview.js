// The preview page's script (page.html): two BVH clips, the input and its
// edit, drawn with three.js (BVHLoader, SkeletonHelper) side by side or
// overlaid and played in sync, with the circumplex disk showing each clip's
// per-window timeline and a cursor at each clip's current time, and, for an
// edit towards an emotion curve, the curve asked for (data.asked_curve).
//
// esbuild bundles this file with three.js into one classic script at build
// time (client/CMakeLists.txt); the page runs it synchronously, so the first
// frame is drawn before the load event (headless screenshots and
// --dump-dom see it).
//
// Time: the playhead T runs over L = the longer clip's duration. With sync
// "normalised" (the default) each clip shows the same fraction of its own
// length, T / L * duration, so when the edit changed the tempo the poses that
// correspond stay side by side; with "real" each clip plays on its own clock,
// min(T, duration), and the shorter one holds its last frame.
//
// URL fragment: #t=SECONDS (the playhead), paused, speed=S,
// layout=side|overlay, sync=normalised|real, scrub=SECONDS (moves the
// scrubber by an input event, as a hand does); e.g. #t=2.5&paused.
//
// State for tests and scripts, in the DOM: #status has data-state
// ("ready" or "error"), data-errors, data-bones-input/-output (bones drawn)
// and data-t; each #cursor-input/-output circle has data-time (the clip's own
// time), data-valence and data-arousal (its point on the disk); the asked
// curve's polyline, when there is one, is #asked-curve with data-keys.
import {
  AnimationMixer,
  BufferAttribute,
  BufferGeometry,
  Box3,
  Color,
  GridHelper,
  Group,
  PerspectiveCamera,
  Points,
  PointsMaterial,
  Quaternion,
  Scene,
  SkeletonHelper,
  Vector3,
  WebGLRenderer,
} from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

const COLORS = { input: '#1f77b4', output: '#2ca02c' };
const SVG_NS = 'http://www.w3.org/2000/svg';
const statusEl = document.getElementById('status');
const errors = [];

function fail(message) {
  errors.push(String(message));
  statusEl.dataset.state = 'error';
  statusEl.dataset.errors = String(errors.length);
  statusEl.textContent = 'error: ' + errors.join('; ');
  statusEl.hidden = false;
}
window.addEventListener('error', (e) => fail(e.message));
window.addEventListener('unhandledrejection', (e) => fail(e.reason));

function parseFragment() {
  const o = {};
  for (const part of location.hash.replace(/^#/, '').split('&')) {
    if (!part) continue;
    const [k, v] = part.split('=');
    o[decodeURIComponent(k)] = v === undefined ? true : decodeURIComponent(v);
  }
  return o;
}

// The timeline's point at `t` seconds: linear between window centres, the
// first or last window outside them.
function pointAt(timeline, t) {
  const n = timeline.length;
  if (n === 0) return [0, 0];
  if (t <= timeline[0][0]) return [timeline[0][1], timeline[0][2]];
  if (t >= timeline[n - 1][0]) return [timeline[n - 1][1], timeline[n - 1][2]];
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (timeline[mid][0] <= t) lo = mid;
    else hi = mid;
  }
  const [t0, v0, a0] = timeline[lo];
  const [t1, v1, a1] = timeline[hi];
  const u = t1 > t0 ? (t - t0) / (t1 - t0) : 0;
  return [v0 + u * (v1 - v0), a0 + u * (a1 - a0)];
}

function svg(tag, attrs, parent) {
  const el = document.createElementNS(SVG_NS, tag);
  for (const [k, v] of Object.entries(attrs)) el.setAttribute(k, String(v));
  if (parent) parent.appendChild(el);
  return el;
}

function drawDisk(data) {
  const disk = document.getElementById('disk');
  svg('circle', { cx: 0, cy: 0, r: 1, class: 'rim' }, disk);
  svg('line', { x1: -1, y1: 0, x2: 1, y2: 0, class: 'axis' }, disk);
  svg('line', { x1: 0, y1: -1, x2: 0, y2: 1, class: 'axis' }, disk);
  const axisLabels = [
    ['pleasant', 0.97, -0.04, 'end'],
    ['unpleasant', -0.97, -0.04, 'start'],
    ['intense', 0, -1.06, 'middle'],
    ['mild', 0, 1.11, 'middle'],
  ];
  for (const [text, x, y, anchor] of axisLabels) {
    svg('text', { x, y, 'text-anchor': anchor, class: 'axis-label' }, disk).textContent = text;
  }
  for (const w of data.words || []) {
    svg('circle', { cx: w.valence, cy: -w.arousal, r: 0.008, class: 'word' }, disk);
    svg('text', {
      x: 0.9 * w.valence,
      y: -0.9 * w.arousal + 0.012,
      'text-anchor': 'middle',
      class: 'word-label',
    }, disk).textContent = w.name;
  }
  // Under the timelines: the curve asked for, [time_s, valence, arousal] per
  // key in the output's seconds, dashed through a marker at each key.
  const asked = data.asked_curve || [];
  if (asked.length > 0) {
    const pts = asked.map(([, v, a]) => `${v.toFixed(4)},${(-a).toFixed(4)}`).join(' ');
    svg('polyline', { points: pts, class: 'asked-curve', id: 'asked-curve', 'data-keys': asked.length }, disk);
    for (const [, v, a] of asked) svg('circle', { cx: v, cy: -a, r: 0.022, class: 'asked-key' }, disk);
    document.getElementById('asked-note').hidden = false;
  }
  for (const c of data.clips) {
    const pts = c.timeline.map(([, v, a]) => `${v.toFixed(4)},${(-a).toFixed(4)}`).join(' ');
    svg('polyline', { points: pts, class: 'timeline', stroke: COLORS[c.role], id: `timeline-${c.role}` }, disk);
    svg('rect', {
      x: c.point.valence - 0.025, y: -c.point.arousal - 0.025, width: 0.05, height: 0.05,
      class: 'mean', stroke: COLORS[c.role],
    }, disk);
  }
  const cursors = {};
  for (const c of data.clips) {
    cursors[c.role] = svg('circle', { r: 0.04, class: 'cursor', fill: COLORS[c.role], id: `cursor-${c.role}` }, disk);
  }
  return cursors;
}

// One clip: its bones under a group that turns the file's up axis to +Y and
// shifts it for the layout, a SkeletonHelper for the bones and points at the
// joints.
function makeSkeleton(clipData, scene) {
  const result = new BVHLoader().parse(clipData.bvh);
  const root = result.skeleton.bones[0];
  const group = new Group();
  const upAxes = [new Vector3(1, 0, 0), new Vector3(0, 1, 0), new Vector3(0, 0, 1)];
  const up = upAxes[clipData.up_axis ?? 1].clone().multiplyScalar(clipData.up_sign ?? 1);
  group.quaternion.copy(new Quaternion().setFromUnitVectors(up, new Vector3(0, 1, 0)));
  group.add(root);
  scene.add(group);
  const helper = new SkeletonHelper(root);
  const color = new Color(COLORS[clipData.role]);
  helper.setColors(color, color);
  scene.add(helper);
  const bones = result.skeleton.bones;
  const jointGeometry = new BufferGeometry();
  jointGeometry.setAttribute('position', new BufferAttribute(new Float32Array(bones.length * 3), 3));
  const joints = new Points(jointGeometry, new PointsMaterial({ color, size: 5, sizeAttenuation: false }));
  joints.frustumCulled = false;
  scene.add(joints);
  const mixer = new AnimationMixer(root);
  mixer.clipAction(result.clip).play();
  const duration = result.clip.duration;
  const drawnBones = bones.filter((b) => b.parent && b.parent.isBone).length;
  const world = new Vector3();
  return {
    data: clipData, group, root, helper, joints, mixer, duration, drawnBones,
    // Poses the bones at `t` seconds (held at the last frame past the end).
    pose(t) {
      this.mixer.setTime(Math.max(0, Math.min(t, this.duration - 1e-6)));
      this.group.updateMatrixWorld(true);
      const pos = jointGeometry.getAttribute('position');
      bones.forEach((b, i) => {
        b.getWorldPosition(world);
        pos.setXYZ(i, world.x, world.y, world.z);
      });
      pos.needsUpdate = true;
    },
    // Bounds of the joints over the clip (the group's offset excluded).
    bounds() {
      const box = new Box3();
      const saved = this.group.position.clone();
      this.group.position.set(0, 0, 0);
      for (let i = 0; i <= 24; ++i) {
        this.pose((i / 24) * this.duration);
        for (const b of bones) box.expandByPoint(b.getWorldPosition(world));
      }
      this.group.position.copy(saved);
      return box;
    },
  };
}

function main() {
  const data = JSON.parse(document.getElementById('preview-data').textContent);
  const fragment = parseFragment();
  const stage = document.getElementById('stage');
  const renderer = new WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setClearColor(0xfafafa);
  stage.prepend(renderer.domElement);
  const scene = new Scene();
  const camera = new PerspectiveCamera(35, 1, 0.01, 1e6);

  const clips = data.clips.map((c) => makeSkeleton(c, scene));
  const boxes = clips.map((c) => c.bounds());
  const union = boxes[0].clone().union(boxes[1]);
  const size = union.getSize(new Vector3());
  const height = Math.max(size.y, 1e-6);
  // Side by side along the horizontal axis the clips move least along.
  const sideAxis = size.x <= size.z ? 'x' : 'z';
  const viewAxis = sideAxis === 'x' ? 'z' : 'x';
  const grid = new GridHelper(1, 10, 0xbbbbbb, 0xdddddd);
  scene.add(grid);

  const cursors = drawDisk(data);
  const L = Math.max(clips[0].duration, clips[1].duration, 1e-6);
  const scrub = document.getElementById('scrub');
  const playButton = document.getElementById('play');
  const speedSelect = document.getElementById('speed');
  const layoutSelect = document.getElementById('layout');
  const syncSelect = document.getElementById('sync');
  const clock = document.getElementById('clock');
  scrub.max = String(L);

  const state = {
    t: Math.min(Math.max(parseFloat(fragment.t) || 0, 0), L),
    playing: !fragment.paused,
    speed: parseFloat(fragment.speed) || 1,
    layout: fragment.layout === 'overlay' ? 'overlay' : 'side',
    sync: fragment.sync === 'real' ? 'real' : 'normalised',
  };
  speedSelect.value = String(state.speed);
  if (speedSelect.value === '') {
    const o = document.createElement('option');
    o.value = o.textContent = String(state.speed);
    speedSelect.appendChild(o);
    speedSelect.value = o.value;
  }
  layoutSelect.value = state.layout;
  syncSelect.value = state.sync;

  function frameCamera() {
    const gap = state.layout === 'side' ? size[sideAxis] + 0.35 * height : 0;
    // The input on the left: screen-right is +x seen from +z, -z seen from +x.
    const right = sideAxis === 'x' ? 1 : -1;
    clips.forEach((c, i) => {
      c.group.position.set(0, 0, 0);
      c.group.position[sideAxis] = (i === 0 ? -0.5 : 0.5) * gap * right;
    });
    const w = size[sideAxis] + gap;
    const centre = union.getCenter(new Vector3());
    grid.position.set(centre.x, union.min.y, centre.z);
    grid.scale.setScalar(1.2 * Math.max(w, size[viewAxis], height));
    const rect = stage.getBoundingClientRect();
    const width = Math.max(rect.width, 100);
    const h = Math.max(rect.height, 100);
    renderer.setSize(width, h, false);
    renderer.domElement.style.width = '100%';
    renderer.domElement.style.height = '100%';
    camera.aspect = width / h;
    const tanV = Math.tan((camera.fov * Math.PI) / 360);
    view.dist = 1.15 * Math.max(height / (2 * tanV), w / (2 * tanV * camera.aspect));
    view.centre = centre;
    camera.near = view.dist / 100;
    camera.far = view.dist * 100 + size[viewAxis];
    camera.updateProjectionMatrix();
  }

  // The camera follows the clips' roots on the ground (a clip that walks
  // stays in frame) and keeps its distance and height.
  const view = { dist: 1, centre: new Vector3() };
  const rootWorld = new Vector3();
  function placeCamera() {
    const target = view.centre.clone();
    target.x = target.z = 0;
    for (const c of clips) {
      c.root.getWorldPosition(rootWorld);
      target.x += rootWorld.x / clips.length;
      target.z += rootWorld.z / clips.length;
    }
    camera.position.copy(target);
    camera.position[viewAxis] += view.dist;
    camera.position.y += 0.2 * height;
    camera.lookAt(target);
  }

  function clipTime(c) {
    return state.sync === 'normalised' ? (state.t / L) * c.duration : Math.min(state.t, c.duration);
  }

  function draw() {
    const times = clips.map(clipTime);
    clips.forEach((c, i) => {
      c.pose(times[i]);
      const [v, a] = pointAt(c.data.timeline, times[i]);
      const cursor = cursors[c.data.role];
      cursor.setAttribute('cx', v.toFixed(4));
      cursor.setAttribute('cy', (-a).toFixed(4));
      cursor.dataset.time = times[i].toFixed(4);
      cursor.dataset.valence = v.toFixed(4);
      cursor.dataset.arousal = a.toFixed(4);
      document.getElementById(`time-${c.data.role}`).textContent =
        `${times[i].toFixed(2)} / ${c.duration.toFixed(2)} s · valence ${v.toFixed(2)}, arousal ${a.toFixed(2)}`;
    });
    placeCamera();
    renderer.render(scene, camera);
    scrub.value = String(state.t);
    clock.textContent = `${state.t.toFixed(2)} / ${L.toFixed(2)} s`;
    statusEl.dataset.t = state.t.toFixed(4);
  }

  // One animation loop while playing; `last` is the previous frame's
  // timestamp (null on the loop's first frame).
  let looping = false;
  let last = null;
  function setPlaying(p) {
    state.playing = p;
    playButton.textContent = p ? 'Pause' : 'Play';
    if (p && !looping) {
      looping = true;
      last = null;
      requestAnimationFrame(tick);
    }
  }
  function tick(now) {
    if (!state.playing) {
      looping = false;
      return;
    }
    if (last !== null) {
      const dt = Math.min(Math.max((now - last) / 1000, 0), 0.25);
      state.t += dt * state.speed;
      if (state.t > L) state.t %= L;
    }
    last = now;
    draw();
    requestAnimationFrame(tick);
  }

  playButton.addEventListener('click', () => setPlaying(!state.playing));
  scrub.addEventListener('input', () => {
    state.t = parseFloat(scrub.value) || 0;
    draw();
  });
  speedSelect.addEventListener('change', () => { state.speed = parseFloat(speedSelect.value) || 1; });
  layoutSelect.addEventListener('change', () => { state.layout = layoutSelect.value; frameCamera(); draw(); });
  syncSelect.addEventListener('change', () => { state.sync = syncSelect.value; draw(); });
  window.addEventListener('resize', () => { frameCamera(); draw(); });
  document.addEventListener('keydown', (e) => {
    if (e.key === ' ' && e.target.tagName !== 'SELECT') {
      e.preventDefault();
      setPlaying(!state.playing);
    }
  });

  for (const c of clips) {
    document.getElementById(`name-${c.data.role}`).textContent = c.data.file;
    statusEl.dataset[`bones${c.data.role[0].toUpperCase()}${c.data.role.slice(1)}`] = String(c.drawnBones);
  }
  frameCamera();
  draw();
  // #scrub=SECONDS moves the scrubber as a hand would (an input event).
  if (fragment.scrub !== undefined) {
    scrub.value = String(fragment.scrub);
    scrub.dispatchEvent(new Event('input'));
  }
  if (errors.length === 0) {
    statusEl.dataset.state = 'ready';
    statusEl.dataset.errors = '0';
  }
  setPlaying(state.playing);
}

try {
  main();
} catch (e) {
  console.error(e);
  fail((e && e.message) || e);
}
