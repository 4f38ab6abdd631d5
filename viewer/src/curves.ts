// Curves over the last seconds (the event rate, the bus load, ...), each with its own scale, drawn on one canvas.
export interface Series {
  label: string;
  colour: string;
  unit: string;
  floor: number; // the scale's top is at least this, else a quarter above the highest value shown
  points: { t: number; v: number }[]; // t: ms (performance.now())
}

export class Curves {
  readonly series: Series[] = [];
  constructor(private readonly canvas: HTMLCanvasElement, private readonly windowMs = 10000) {}

  add(label: string, colour: string, unit: string, floor: number): Series {
    const s = { label, colour, unit, floor, points: [] };
    this.series.push(s);
    return s;
  }

  push(s: Series, v: number, t = performance.now()): void {
    s.points.push({ t, v });
    while (s.points.length > 0 && s.points[0].t < t - this.windowMs) s.points.shift();
  }

  draw(now = performance.now()): void {
    const { canvas } = this;
    if (canvas.width !== canvas.clientWidth || canvas.height !== canvas.clientHeight) {
      canvas.width = canvas.clientWidth;
      canvas.height = canvas.clientHeight;
    }
    const context = canvas.getContext("2d")!;
    const { width, height } = canvas;
    context.fillStyle = "#14181d";
    context.fillRect(0, 0, width, height);
    context.strokeStyle = "#2a3038";
    for (let s = 0; s <= this.windowMs / 1000; ++s) {
      const x = width - (s * 1000 * width) / this.windowMs;
      context.beginPath();
      context.moveTo(x, 0);
      context.lineTo(x, height);
      context.stroke();
    }
    context.font = "11px sans-serif";
    this.series.forEach((s, i) => {
      const max = Math.max(s.floor, 1.25 * Math.max(...s.points.map((p) => p.v)));
      context.strokeStyle = s.colour;
      context.lineWidth = 1.5;
      context.beginPath();
      s.points.forEach((p, j) => {
        const x = width - ((now - p.t) * width) / this.windowMs;
        const y = height - 4 - (p.v / max) * (height - 20);
        if (j === 0) context.moveTo(x, y);
        else context.lineTo(x, y);
      });
      context.stroke();
      const last = s.points.at(-1);
      context.fillStyle = s.colour;
      const value = last ? `${last.v.toFixed(last.v < 10 ? 2 : 0)} ${s.unit}` : "-";
      context.fillText(`${s.label} ${value}`, 6 + i * 150, 12);
    });
  }
}
