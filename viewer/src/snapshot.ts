// A snapshot: a PNG of each view and the cloud as binary PLY (x, y, z in mm as floats, red, green, blue), as
// `ergbd reconstruct` writes cloud.ply.
import type { Intrinsics } from "./cloud";

export function ply(k: Intrinsics, mm: Uint16Array, rgb: Uint8Array | undefined): Blob {
  const points: number[] = [];
  for (let v = 0; v < k.height; ++v) {
    for (let u = 0; u < k.width; ++u) {
      const i = v * k.width + u;
      if (mm[i] > 0) points.push(i);
    }
  }
  const header = "ply\nformat binary_little_endian 1.0\n" + `element vertex ${points.length}\n` +
    "property float x\nproperty float y\nproperty float z\n" +
    "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  const body = new DataView(new ArrayBuffer(points.length * 15));
  points.forEach((i, n) => {
    const u = i % k.width, v = Math.floor(i / k.width), z = mm[i];
    const at = n * 15;
    body.setFloat32(at, ((u - k.cx) / k.fx) * z, true);
    body.setFloat32(at + 4, ((v - k.cy) / k.fy) * z, true);
    body.setFloat32(at + 8, z, true);
    const [r, g, b] = rgb && (rgb[3 * i] || rgb[3 * i + 1] || rgb[3 * i + 2])
      ? [rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]] : [128, 128, 128]; // colourless: grey
    body.setUint8(at + 12, r);
    body.setUint8(at + 13, g);
    body.setUint8(at + 14, b);
  });
  return new Blob([header, body.buffer], { type: "application/octet-stream" });
}

export function download(name: string, blob: Blob): void {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob);
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

export async function png(canvas: HTMLCanvasElement): Promise<Blob> {
  return new Promise((resolve, reject) =>
    canvas.toBlob((b) => (b ? resolve(b) : reject(new Error("the canvas gave no PNG"))), "image/png"));
}
