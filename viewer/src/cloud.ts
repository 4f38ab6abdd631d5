// The coloured point cloud in 3D: the depth image (16-bit, mm) and the colour image are textures, and the vertex
// shader unprojects each pixel through the camera's intrinsics, so a frame costs two texture uploads, not a cloud.
import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import { turboGlsl } from "./colormap";

export interface Intrinsics {
  width: number;
  height: number;
  fx: number;
  fy: number;
  cx: number;
  cy: number;
}

const vertexShader = `
precision highp float;
precision highp usampler2D;
uniform usampler2D depthMap;
uniform sampler2D colourMap;
uniform vec4 intrinsics;   // fx, fy, cx, cy
uniform vec2 depthRange;   // mm, for the colour by depth
uniform float pointSize;
uniform int colourBy;      // 0 depth, 1 colour
out vec3 vColour;
${turboGlsl}
void main() {
  ivec2 pixel = ivec2(position.xy);
  uint d = texelFetch(depthMap, pixel, 0).r;
  if (d == 0u) {  // no depth: outside the clip volume
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    gl_PointSize = 0.0;
    return;
  }
  float z = float(d);
  vec3 p = vec3((position.x - intrinsics.z) / intrinsics.x * z, (position.y - intrinsics.w) / intrinsics.y * z, z);
  // The camera's optical frame (x right, y down, z ahead) in three.js's (y up, looking down -z); mm to m.
  gl_Position = projectionMatrix * modelViewMatrix * vec4(p.x * 0.001, -p.y * 0.001, -p.z * 0.001, 1.0);
  gl_PointSize = pointSize;
  if (colourBy == 0) {
    vColour = turbo((z - depthRange.x) / max(depthRange.y - depthRange.x, 1.0));
  } else {
    vec3 c = texelFetch(colourMap, pixel, 0).rgb;
    vColour = (c == vec3(0.0)) ? vec3(0.35) : c;  // black: no colour
  }
}`;

const fragmentShader = `
precision highp float;
in vec3 vColour;
out vec4 colour;
void main() { colour = vec4(vColour, 1.0); }`;

export class CloudView {
  readonly renderer: THREE.WebGLRenderer;
  private readonly scene = new THREE.Scene();
  private readonly camera = new THREE.PerspectiveCamera(45, 1, 0.01, 100);
  private readonly controls: OrbitControls;
  private material?: THREE.ShaderMaterial;
  private depth?: THREE.DataTexture;
  private colour?: THREE.DataTexture;
  private intrinsics?: Intrinsics;
  private orbitDepth?: number; // m: the first frame's middle depth, which the view orbits about
  private dirty = true;

  constructor(private readonly canvas: HTMLCanvasElement) {
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: false, preserveDrawingBuffer: true });
    this.renderer.setClearColor(0x101418);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.addEventListener("change", () => (this.dirty = true));
    new ResizeObserver(() => this.resize()).observe(canvas);
    const loop = () => {
      if (this.dirty && this.material) {
        this.renderer.render(this.scene, this.camera);
        this.dirty = false;
      }
      requestAnimationFrame(loop);
    };
    requestAnimationFrame(loop);
  }

  /// The camera's intrinsics (from camera_info): builds the points, one per pixel, the first time or on a change.
  setIntrinsics(k: Intrinsics): void {
    const same = this.intrinsics && JSON.stringify(this.intrinsics) === JSON.stringify(k);
    if (same) return;
    const first = !this.intrinsics;
    this.intrinsics = k;
    const pixels = new Float32Array(k.width * k.height * 3);
    for (let v = 0, i = 0; v < k.height; ++v) {
      for (let u = 0; u < k.width; ++u, i += 3) {
        pixels[i] = u;
        pixels[i + 1] = v;
      }
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(pixels, 3));
    this.depth = new THREE.DataTexture(new Uint16Array(k.width * k.height), k.width, k.height,
                                       THREE.RedIntegerFormat, THREE.UnsignedShortType);
    this.depth.internalFormat = "R16UI";
    this.colour = new THREE.DataTexture(new Uint8Array(k.width * k.height * 4), k.width, k.height, THREE.RGBAFormat);
    for (const t of [this.depth, this.colour]) {
      t.minFilter = t.magFilter = THREE.NearestFilter;
      t.flipY = false;
      t.needsUpdate = true;
    }
    const old = this.material?.uniforms;
    this.material = new THREE.ShaderMaterial({
      glslVersion: THREE.GLSL3,
      vertexShader,
      fragmentShader,
      uniforms: {
        depthMap: { value: this.depth },
        colourMap: { value: this.colour },
        intrinsics: { value: new THREE.Vector4(k.fx, k.fy, k.cx, k.cy) },
        depthRange: old?.depthRange ?? { value: new THREE.Vector2(100, 1000) },
        pointSize: old?.pointSize ?? { value: 2 },
        colourBy: old?.colourBy ?? { value: 0 },
      },
    });
    this.scene.clear();
    const points = new THREE.Points(geometry, this.material);
    points.frustumCulled = false;
    this.scene.add(points);
    if (first && this.orbitDepth) this.resetView();
    this.dirty = true;
  }

  /// A depth image, 16-bit mm (0 none), row-major, and the range its colours span.
  setDepth(mm: Uint16Array, range: [number, number]): void {
    if (!this.depth || !this.material) return;
    (this.depth.image.data as Uint16Array).set(mm.subarray(0, this.depth.image.data!.length));
    this.depth.needsUpdate = true;
    this.material.uniforms.depthRange.value.set(range[0], range[1]);
    if (this.orbitDepth === undefined) {
      this.orbitDepth = (range[0] + range[1]) / 2000;
      this.resetView();
    }
    this.dirty = true;
  }

  /// A colour image, RGB bytes (black none).
  setColour(rgb: Uint8Array): void {
    if (!this.colour) return;
    const rgba = this.colour.image.data as Uint8Array;
    for (let i = 0, j = 0; j < rgba.length && i + 2 < rgb.length; i += 3, j += 4) {
      rgba[j] = rgb[i];
      rgba[j + 1] = rgb[i + 1];
      rgba[j + 2] = rgb[i + 2];
      rgba[j + 3] = 255;
    }
    this.colour.needsUpdate = true;
    this.dirty = true;
  }

  set pointSize(size: number) {
    if (this.material) this.material.uniforms.pointSize.value = size;
    this.dirty = true;
  }

  set colourBy(by: "depth" | "colour") {
    if (this.material) this.material.uniforms.colourBy.value = by === "depth" ? 0 : 1;
    this.dirty = true;
  }

  /// Back to the camera's own view: the cloud seen from where the camera saw it, with its field of view, orbiting
  /// about the point ahead at the scene's middle depth.
  resetView(): void {
    const k = this.intrinsics;
    if (!k) return;
    this.camera.fov = (2 * Math.atan(k.height / 2 / k.fy) * 180) / Math.PI;
    this.camera.position.set(0, 0, 0);
    this.controls.target.set(0, 0, -(this.orbitDepth ?? 0.5));
    this.controls.update();
    this.resize();
  }

  private resize(): void {
    const { clientWidth: w, clientHeight: h } = this.canvas;
    if (w === 0 || h === 0) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }
}
