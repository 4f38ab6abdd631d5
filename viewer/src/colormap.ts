// Turbo (Google's colour map) as its published polynomial fit, in JavaScript and GLSL, so that the 3D view and the
// depth image colour a depth alike.
const R = [0.13572138, 4.6153926, -42.66032258, 132.13108234, -152.94239396, 59.28637943];
const G = [0.09140261, 2.19418839, 4.84296658, -14.18503333, 4.27729857, 2.82956604];
const B = [0.1066733, 12.64194608, -60.58204836, 110.36276771, -89.90310912, 27.34824973];

function poly(c: number[], x: number): number {
  return c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
}

/// x in 0..1 (clamped) to RGB bytes.
export function turbo(x: number): [number, number, number] {
  const t = Math.min(1, Math.max(0, x));
  const byte = (c: number[]) => Math.round(255 * Math.min(1, Math.max(0, poly(c, t))));
  return [byte(R), byte(G), byte(B)];
}

const glslPoly = (c: number[]) =>
  `${c[0]} + x * (${c[1]} + x * (${c[2]} + x * (${c[3]} + x * (${c[4]} + x * ${c[5]}))))`;

export const turboGlsl = `
vec3 turbo(float x) {
  x = clamp(x, 0.0, 1.0);
  return clamp(vec3(${glslPoly(R)}, ${glslPoly(G)}, ${glslPoly(B)}), 0.0, 1.0);
}`;
