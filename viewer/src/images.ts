// The 2D views: the depth image with its colour bar, the colour image with its coverage, the temporal map.
import { turbo } from "./colormap";

/// The range a depth image's colours span: its 2nd to 98th percentile (mm), so that a few stray pixels do not
/// flatten the rest. Null when it has no depth.
export function depthRange(mm: Uint16Array): [number, number] | null {
  const histogram = new Uint32Array(65536);
  let n = 0;
  for (const d of mm) {
    if (d > 0) {
      ++histogram[d];
      ++n;
    }
  }
  if (n === 0) return null;
  const at = (share: number) => {
    let seen = 0;
    for (let d = 1; d < histogram.length; ++d) {
      seen += histogram[d];
      if (seen >= share * n) return d;
    }
    return 65535;
  };
  const low = at(0.02);
  return [low, Math.max(at(0.98), low + 1)];
}

// Turbo in 256 steps: a pixel is a look-up, not a polynomial.
const TURBO_TABLE = new Uint8Array(256 * 3);
for (let i = 0; i < 256; ++i) TURBO_TABLE.set(turbo(i / 255), 3 * i);

function put(canvas: HTMLCanvasElement, width: number, height: number, fill: (rgba: Uint8ClampedArray) => void) {
  if (canvas.width !== width || canvas.height !== height) {
    canvas.width = width;
    canvas.height = height;
  }
  const context = canvas.getContext("2d")!;
  const image = context.createImageData(width, height);
  fill(image.data);
  context.putImageData(image, 0, 0);
}

export function drawDepth(canvas: HTMLCanvasElement, mm: Uint16Array, width: number, height: number,
                          range: [number, number]): void {
  const scale = 255 / (range[1] - range[0]);
  put(canvas, width, height, (rgba) => {
    for (let i = 0; i < width * height; ++i) {
      const d = mm[i];
      const j = 4 * i;
      if (d === 0) {
        rgba[j] = rgba[j + 1] = rgba[j + 2] = 0;
      } else {
        const k = 3 * Math.min(255, Math.max(0, Math.round((d - range[0]) * scale)));
        rgba[j] = TURBO_TABLE[k];
        rgba[j + 1] = TURBO_TABLE[k + 1];
        rgba[j + 2] = TURBO_TABLE[k + 2];
      }
      rgba[j + 3] = 255;
    }
  });
}

/// The colour bar beside the depth image: near at the bottom, far at the top, labelled in mm.
export function drawColourBar(canvas: HTMLCanvasElement, range: [number, number]): void {
  const context = canvas.getContext("2d")!;
  const { width, height } = canvas;
  context.clearRect(0, 0, width, height);
  const bar = 14;
  for (let y = 0; y < height; ++y) {
    const [r, g, b] = turbo(1 - y / (height - 1));
    context.fillStyle = `rgb(${r},${g},${b})`;
    context.fillRect(0, y, bar, 1);
  }
  context.fillStyle = "#ddd";
  context.font = "11px sans-serif";
  context.textBaseline = "top";
  context.fillText(`${range[1]} mm`, bar + 4, 0);
  context.textBaseline = "bottom";
  context.fillText(`${range[0]} mm`, bar + 4, height);
}

/// Draws RGB bytes; returns the share of pixels with depth that have a colour (black: none).
export function drawColour(canvas: HTMLCanvasElement, rgb: Uint8Array, width: number, height: number,
                           depth?: Uint16Array): number {
  let withDepth = 0;
  let coloured = 0;
  put(canvas, width, height, (rgba) => {
    for (let i = 0; i < width * height; ++i) {
      const r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
      rgba[4 * i] = r;
      rgba[4 * i + 1] = g;
      rgba[4 * i + 2] = b;
      rgba[4 * i + 3] = 255;
      if (!depth || depth[i] > 0) {
        ++withDepth;
        if (r || g || b) ++coloured;
      }
    }
  });
  return withDepth ? coloured / withDepth : 0;
}

/// The temporal map (32-bit float, 0..1 the pixel's place in the scan, negative none), in turbo.
export function drawTemporal(canvas: HTMLCanvasElement, values: Float32Array, width: number, height: number): void {
  put(canvas, width, height, (rgba) => {
    for (let i = 0; i < width * height; ++i) {
      const t = values[i];
      const j = 4 * i;
      if (!(t >= 0)) {
        rgba[j] = rgba[j + 1] = rgba[j + 2] = 0;
      } else {
        const k = 3 * Math.round(255 * Math.min(1, t));
        rgba[j] = TURBO_TABLE[k];
        rgba[j + 1] = TURBO_TABLE[k + 1];
        rgba[j + 2] = TURBO_TABLE[k + 2];
      }
      rgba[j + 3] = 255;
    }
  });
}
