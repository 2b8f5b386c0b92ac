// Label placement with collision avoidance, shared by the 3D view (DOM labels) and the b-plane (canvas text).
// Labels are placed greedily in priority order: each takes the first candidate position around its
// anchor that stays inside the view and overlaps no fixed box and no label placed before it; a label
// with no such position is left out (the caller hides it).

/** Gap (px) between an anchor point and its label, and between two labels. */
const GAP = 6;

/** Candidate offsets of a w x h box from its anchor: right, left, above, below, then the diagonals. */
function candidates(w, h) {
  return [
    [GAP, -h / 2], [-GAP - w, -h / 2], [-w / 2, -GAP - h], [-w / 2, GAP],
    [GAP, -GAP - h], [GAP, GAP], [-GAP - w, -GAP - h], [-GAP - w, GAP],
    [2 * GAP, -1.5 * h - GAP], [2 * GAP, 0.5 * h + GAP], [-2 * GAP - w, -1.5 * h - GAP], [-2 * GAP - w, 0.5 * h + GAP],
  ];
}

/** Whether two boxes {x, y, w, h} overlap (touching edges do not). */
export function overlaps(a, b) {
  return a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h;
}

/**
 * Place labels inside a width x height view.
 * @param {{x: number, y: number, w: number, h: number}[]} items anchors (x, y) and label sizes, in
 *   priority order (the first is placed first)
 * @param {number} width
 * @param {number} height
 * @param {{x: number, y: number, w: number, h: number}[]} fixed boxes no label may cover (a legend)
 * @returns {({x: number, y: number, w: number, h: number} | null)[]} each item's box, or null when it
 *   does not fit
 */
export function placeLabels(items, width, height, fixed = []) {
  const taken = [...fixed];
  return items.map((item) => {
    if (item.w > width || item.h > height) return null;
    for (const [dx, dy] of candidates(item.w, item.h)) {
      const box = {
        x: Math.min(Math.max(0, item.x + dx), width - item.w),
        y: Math.min(Math.max(0, item.y + dy), height - item.h),
        w: item.w,
        h: item.h,
      };
      const moved = Math.hypot(box.x - (item.x + dx), box.y - (item.y + dy));
      if (moved > item.w + GAP) continue; // clamped too far from its anchor to belong to it
      if (taken.some((other) => overlaps(box, other))) continue;
      taken.push(box);
      return box;
    }
    return null;
  });
}
