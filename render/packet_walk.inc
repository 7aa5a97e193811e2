// The packet walk's body, written once for any lane width (no include guard: meant to be
// included more than once). renderer.cpp includes it once per instruction set, each time
// inside that set's target region (render/simd_target.h) and after the set's primitives, with
//   PHOTIC_PK        the namespace of the primitives (pk8: AVX2, pk16: AVX-512), which
//                    defines kW (the lanes), vf, vi, vm (float, int and mask vectors) and the
//                    operations below on them;
//   PHOTIC_PK_TRACE  the Renderer member this defines (tracePackets8, tracePackets16).
// The primitives are the same IEEE operations at every width, so each width gives the one-ray
// walk's images bit for bit (tests/render/packets_test.cpp runs every width the CPU has), but
// for rare line pixels: the width sets the order of a tile's line tests (PelHint).

namespace PHOTIC_PK {
namespace {

// Lanes m of v into p: a blend and a full store. A full store forwards to the next step's
// loads; masked stores do not, and AVX2's vmaskmov stores are slow on AMD's cores.
inline void st(float* p, vm m, vf v) { store(p, blend(m, ld(p), v)); }
inline void sti(int32_t* p, vm m, vi v) { storei(p, blendi(m, ldi(p), v)); }

// PreIntegrator::Piece by fields, each an array of kW lanes.
struct alignas(kW * 4) PieceSlots {
  float f[kPieceFields][kW];
};

// The lanes' state, one array of kW per quantity (structure of arrays).
struct alignas(kW * 4) Lanes {
  using F = float[kW];
  using U = int32_t[kW];
  F o[3], u[3], v[3], d[3];      // the ray frame
  F rx[3], ry[3], rz[3], rs[3];  // the ring: projection, depth, scalar
  U rid[3];                      // vertex ids, biased by 2^31 (the compares are signed)
  F e[3];
  U tet, face, steps;
  F tIn, sIn, tStart;
  U pg[3];  // the entry point as walkStep's FacePoint: vertex ids and weights (isosurface normals)
  F pw[3];
  F acc[4];
  U piece;         // the TF piece of sIn
  F segS, segLen;  // the last vector step's segment: its start scalar and length
  PieceSlots p;    // its record
  // The lanes that cross an isosurface in the last vector step (isoBits there): where their
  // segment started (depth, scalar, the entry point's ids and weights) and its cell.
  F isoT, isoS;
  U isoTet;
  U isoPg[3];
  F isoPw[3];
};

// A piece per lane in registers.
struct PieceLanes {
  vf f[kPieceFields];
  static PieceLanes load(const PieceSlots& slots) {
    PieceLanes p;
    for (int k = 0; k < kPieceFields; ++k) p.f[k] = ld(slots.f[k]);
    return p;
  }
  // Piece j[i] of the table (one row of kPieceFields floats per piece) in lanes m, one lane at
  // a time, each field broadcast from the row and blended into its lane (the other lanes are
  // 0): in a vector step only one or two lanes cross into a new piece, 13 gathers cost far
  // more than their few loads, and lanes written to memory one by one and read back as
  // vectors would wait for the stores to retire.
  static PieceLanes gather(const PieceRow* table, vi j, vm m) {
    alignas(64) int32_t index[kW];
    storei(index, j);
    PieceLanes p;
    for (int k = 0; k < kPieceFields; ++k) p.f[k] = c(0.0f);
    for (unsigned b = bits(m); b; b &= b - 1) {
      const int i = __builtin_ctz(b);
      const vm lane = laneMask(i);
      const PieceRow& row = table[index[i]];
      for (int k = 0; k < kPieceFields; ++k) p.f[k] = blend(lane, p.f[k], c(row.f[k]));
    }
    return p;
  }
  // The same from the table field by field (rows[k][j]: field k of piece j, up to
  // kPermutePieces pieces), each field by one permute of its row.
  static PieceLanes permute(const float (*rows)[kPieceRowLength], vi j, vm m) {
    PieceLanes p;
    for (int k = 0; k < kPieceFields; ++k) p.f[k] = pickPieces(rows[k], j, m);
    return p;
  }
};

// PreIntegrator::pieceOf(s) from the TF's control points (PacketPieces::points, NaN after the
// last): how many of them are at most s, with no branch (the bucket search's steps mispredict,
// once per ray). NaN s gives 0, as pieceOf.
inline int piecesBelow(const float* points, float s) {
  const vf sv = c(s);
  int n = 0;
  for (int k = 0; k < kPieceRowLength; k += kW)
    n += __builtin_popcount(bits(cmp<_CMP_LE_OQ>(ld(points + k), sv)));
  return n;
}

// PreIntegrator::thinSegment by lanes, operation for operation: the colour and alpha of piece
// p's segment from scalar sf to sb over length len, and the lanes where the series applies
// (a transparent piece, or both optical depths below kThinPiece). want: the lanes that count
// (the longer series is computed only when one of them needs it).
[[gnu::always_inline]] inline vm thinSegment(const PieceLanes& p, vf sf, vf sb, vf len, vm want, vf out[4]) {
  const vf one = c(1.0f);
  const vm clear = signs(p.f[kClear]);
  const vf uf = mul(sub(sf, p.f[kBase]), p.f[kInv]), ub = mul(sub(sb, p.f[kBase]), p.f[kInv]);
  const vf a = mul(add(p.f[kTau0], mul(uf, p.f[kDtau])), len), b = mul(add(p.f[kTau0], mul(ub, p.f[kDtau])), len);
  const vf kThin = c(detail::kThinPiece), kThinner = c(detail::kThinnerPiece);
  const vm thin = land(cmp<_CMP_LT_OQ>(a, kThin), cmp<_CMP_LT_OQ>(b, kThin));
  const vm thinner = land(cmp<_CMP_LT_OQ>(a, kThinner), cmp<_CMP_LT_OQ>(b, kThinner));
  const vf x = mul(c(0.5f), add(a, b));
  // alpha = x (1 - x (0.5 - x / 6)), Psi by detail::thinnerPsi.
  vf alpha = mul(x, sub(one, mul(x, sub(c(0.5f), mul(x, c(1.0f / 6.0f))))));
  vf psi = add(add(one, mul(b, add(c(-1.0f / 6.0f), mul(b, c(1.0f / 40.0f))))),
               mul(a, add(add(c(-1.0f / 3.0f), mul(b, c(3.0f / 40.0f))), mul(a, c(1.0f / 15.0f)))));
  const vm thick = landnot(landnot(land(want, thin), clear), thinner);
  if (bits(thick)) {
    // The longer series (detail::thinPsi) between kThinnerPiece and kThinPiece.
    const vf alpha5 =
        mul(x, sub(one, mul(x, sub(c(0.5f), mul(x, sub(c(1.0f / 6.0f), mul(x, sub(c(1.0f / 24.0f), mul(x, c(1.0f / 120.0f))))))))));
    const vf p0 = add(one, mul(b, add(c(-1.0f / 6.0f), mul(b, sub(c(1.0f / 40.0f), mul(b, c(1.0f / 336.0f)))))));
    const vf p1 = add(c(-1.0f / 3.0f), mul(b, sub(c(3.0f / 40.0f), mul(b, c(1.0f / 84.0f)))));
    const vf p2 = sub(c(1.0f / 15.0f), mul(b, c(29.0f / 1680.0f)));
    const vf psi5 = add(p0, mul(a, add(p1, mul(a, sub(p2, mul(a, c(1.0f / 105.0f)))))));
    alpha = blend(thick, alpha, alpha5);
    psi = blend(thick, psi, psi5);
  }
  const vf zeta = sub(one, alpha);
  psi = smin(smax(psi, zeta), one);
  // cf (1 - psi) + cb (psi - zeta) with cf, cb = c0 + u dc; a transparent piece gives 0.
  const vf kc = add(mul(uf, sub(one, psi)), mul(ub, sub(psi, zeta)));
  const vf zero = c(0.0f);
  for (int k = 0; k < 3; ++k) out[k] = blend(clear, add(mul(p.f[kC0 + k], alpha), mul(p.f[kDc + k], kc)), zero);
  out[3] = blend(clear, alpha, zero);
  return lor(clear, thin);
}

}  // namespace
}  // namespace PHOTIC_PK

template <bool kVolume, bool kIso>
void Renderer::PHOTIC_PK_TRACE(const Camera& camera, const RenderSettings& s, const View& view,
                               const WalkRegion* region, const EntryScene::Coverage& coverage,
                               const PacketPieces& packetPieces, int x0, int y0, int x1, int y1, Frame& frame,
                               RenderStats& stats) const {
  using namespace PHOTIC_PK;
  constexpr int N = kW;
  constexpr uint32_t kBias = 0x80000000u;
  const EntryScene& entry = entryOf(region);
  const int tileW = x1 - x0, count = (x1 - x0) * (y1 - y0);
  const glm::vec4 bg = s.background;
  Lanes L{};
  // Each pixel's walk and output, by the tile's pixel (the lanes' pixel[i]): the tile's rays
  // all begin their walks before the lanes take them (begin, below), and a ray that pauses
  // for its line test keeps them in place while its lane takes another pixel. The thread's,
  // so that their memory stays from tile to tile. Tiles above 64x64 pixels keep one per lane
  // instead, each ray begun as its lane takes it.
  // (thread_local objects are reached through references: each use of one would check that
  // it is initialised.)
  thread_local std::vector<Walk> walkOfThread;
  thread_local std::vector<PixelOut> outOfThread;
  std::vector<Walk>& walkOf = walkOfThread;
  std::vector<PixelOut>& outOf = outOfThread;
  // One hint for the line test (PelHint) for all lanes: the lanes' schedule is fixed per
  // tile, so the result stays independent of the thread count.
  PelHint hint;
  // The tests that wait for the tile's end (RenderSettings::pelBatch), there 16 at a time;
  // the thread's, so that its vectors keep their memory from tile to tile.
  thread_local PelWait waitThread;
  PelWait& wait = waitThread;
  wait.clear();
  PelWait* const waitFor = kIso && s.pelBatch ? &wait : nullptr;
  const int isoCount = kIso ? static_cast<int>(s.isosurfaces.size()) : 0;
  int pixel[N];
  // The camera ray's factors of the tile's columns and rows (Camera::rayAt), the thread's.
  thread_local std::vector<double> factorsThread;
  std::vector<double>& factors = factorsThread;
  const int tileH = y1 - y0;
  factors.resize(size_t(tileW + tileH));
  for (int x = 0; x < tileW; ++x) factors[size_t(x)] = camera.columnFactor(x0 + x + 0.5);
  for (int y = 0; y < tileH; ++y) factors[size_t(tileW + y)] = camera.rowFactor(y0 + y + 0.5);
  // The tile's pixels that a ray can enter (the others the background render() filled in),
  // in pixel order (nextCovered), with their farthest entry, camera ray and the plane of the
  // raster's entry face, which neighbouring pixels mostly share: computed once for a run of
  // pixels that enter by the same face.
  struct Covered {
    FacePlane plane;  // of the raster's face (Coverage::entry), where there is one
    Ray ray;
    float farthest;
    int pixel;
  };
  // The planes of the boundary faces the tile's rays leave by (boundaryT's), by face code in
  // a small direct-mapped cache: neighbouring rays mostly leave by the same face.
  constexpr uint32_t kExitPlanes = 16;
  uint32_t exitCode[kExitPlanes];
  FacePlane exitPlanes[kExitPlanes];
  std::fill(exitCode, exitCode + kExitPlanes, kBoundary);
  auto exitPlane = [&](uint32_t code) -> const FacePlane& {
    const uint32_t slot = (code ^ (code >> 4)) % kExitPlanes;
    if (exitCode[slot] != code) {
      exitPlanes[slot] = facePlane(code);
      exitCode[slot] = code;
    }
    return exitPlanes[slot];
  };
  int scan = 0;  // the tile's next pixel nextCovered looks at
  uint32_t lastFace = kBoundary;
  FacePlane lastPlane{glm::dvec3(0.0), glm::dvec3(0.0)};
  auto nextCovered = [&](Covered& cv) {
    for (; scan < count; ++scan) {
      const int p = scan, px = p % tileW, py = p / tileW;
      const float farthest = coverage.farthest(x0 + px, y0 + py);
      if (farthest == -INFINITY) continue;
      const uint32_t face = coverage.entry(x0 + px, y0 + py);
      if (face != kBoundary && face != lastFace) {
        lastPlane = facePlane(face);
        lastFace = face;
      }
      // camera.ray(x + 0.5, y + 0.5), bit for bit.
      cv = Covered{lastPlane, camera.rayAt(factors[size_t(px)], factors[size_t(tileW + py)]), farthest, p};
      ++scan;
      return true;
    }
    return false;
  };
  stats.rays += uint64_t(count);
  // The per-pixel walks and outputs take 472 bytes a pixel (1.9 MB a thread at 64x64): only
  // in tiles of at most 64x64 pixels. Rays pause only at translucent surfaces with translucent
  // lines (an opaque line ends the ray, so its test waits for the tile's end, PelWait; in the
  // lines style the surface is an opaque occluder), and only where the walks are per pixel: a
  // larger tile runs those tests in place.
  constexpr int kMostPooled = 64 * 64;
  const bool perPixel = count <= kMostPooled;
  const bool pooled = kIso && s.pelBatch && s.style != RenderStyle::Lines && perPixel &&
                      std::any_of(s.isosurfaces.begin(), s.isosurfaces.end(),
                                  [](const IsoSpec& i) { return i.pel.enabled && i.opacity < 1.0f; });
  // Lane i's walk and output: its pixel's, or in a larger tile the lane's own (entry i).
  const size_t held = perPixel ? size_t(count) : size_t(N);
  if (walkOf.size() < held) {
    walkOf.resize(held);
    outOf.resize(held);
  }
  const auto walks = [&](int i) -> Walk& { return walkOf[perPixel ? size_t(pixel[i]) : size_t(i)]; };
  const auto outs = [&](int i) -> PixelOut& { return outOf[perPixel ? size_t(pixel[i]) : size_t(i)]; };
  // The next of the tile's begun rays a lane takes (perPixel).
  int next = 0;
  // The pixels whose rays entered (beginWalk), in pixel order: the thread's.
  thread_local std::vector<int> begunThread;
  std::vector<int>& begun = begunThread;
  int begunCount = 0;
  // The TF's pieces (PacketPieces): a row per piece, and field by field for the permutes.
  const PieceRow* const pieceTable = packetPieces.table.data();
  const size_t pieces = packetPieces.table.size();
  const vi pieceCount = ci(int(pieces));
  const float (*const pieceRows)[kPieceRowLength] = packetPieces.rows;
  static_assert(kPermutePieces <= kPieceRowLength, "the rows hold every piece the permutes take");
  const bool permute = pieces <= size_t(kPermutePieces);
  const bool pointsFit = packetPieces.pointsFit;

  auto storePixel = [&](int p, const PixelOut& out) {
    const int x = x0 + p % tileW, y = y0 + p / tileW;
    if (out.stepCap) stats.noteStepCap(x, y, out.stepCapTet);
    writePixel(frame, size_t(y) * size_t(frame.width) + size_t(x), out, bg);
  };
  // Lane i's TF piece, looked up from the scalar sIn when not known (-1), and its record.
  auto putPiece = [&](int i, int& piece, float sIn) {
    if (piece < 0) piece = pointsFit ? piecesBelow(packetPieces.points, sIn) : pre_.pieceOf(sIn);
    L.piece[i] = piece;
    for (int k = 0; k < kPieceFields; ++k) L.p.f[k][i] = pieceTable[piece].f[k];
  };
  // walkStep's integral of lane i's segment in front of the eye, by PreIntegrator::segment,
  // into a, where the vector step took the lane's next cell but not the integral (thick, or
  // over more than one control point): the lane's piece after it. Inline, as the two places
  // that call it had it (a call measured 0.5 % slower on the torso).
  auto segmentAlone = [&](int i, glm::vec4& a) __attribute__((always_inline)) {
    int piece = L.piece[i];
    ++stats.cellSteps;
    if (a.a < s.earlyTermination) composite(a, pre_.segment(L.segS[i], L.sIn[i], L.segLen[i], piece));
    return piece;
  };
  // Lane i from its walk, its piece looked up when not known.
  auto toLane = [&](int i) {
    Walk& w = walks(i);
    for (int k = 0; k < 3; ++k) {
      L.o[k][i] = w.frame.o[k];
      L.u[k][i] = w.frame.u[k];
      L.v[k][i] = w.frame.v[k];
      L.d[k][i] = w.frame.d[k];
      L.rx[k][i] = w.r[k].p.x;
      L.ry[k][i] = w.r[k].p.y;
      L.rz[k][i] = w.r[k].p.z;
      L.rs[k][i] = w.r[k].s;
      L.rid[k][i] = int32_t(w.r[k].id ^ kBias);
      L.e[k][i] = w.e[k];
    }
    L.tet[i] = int32_t(w.tet);
    L.face[i] = w.entryFace;
    L.steps[i] = w.steps;
    L.tIn[i] = w.tIn;
    L.sIn[i] = w.sIn;
    L.tStart[i] = w.tStart;
    for (int k = 0; k < 4; ++k) L.acc[k][i] = w.acc[k];
    if constexpr (kIso)
      for (int k = 0; k < 3; ++k) {
        L.pg[k][i] = int32_t(w.pIn.g[k]);
        L.pw[k][i] = w.pIn.w[k];
      }
    if constexpr (!kVolume) return;
    // segment() with the piece unknown looks it up from the segment's start: the same piece.
    putPiece(i, w.piece, w.sIn);
  };
  // Lane i's walk from the lane (what the vector steps change).
  auto fromLane = [&](int i) {
    Walk& w = walks(i);
    for (int k = 0; k < 3; ++k) {
      w.r[k] = RayVertex{uint32_t(L.rid[k][i]) ^ kBias, glm::vec3(L.rx[k][i], L.ry[k][i], L.rz[k][i]), L.rs[k][i]};
      w.e[k] = L.e[k][i];
    }
    w.tet = uint32_t(L.tet[i]);
    w.entryFace = L.face[i];
    w.steps = L.steps[i];
    w.tIn = L.tIn[i];
    w.sIn = L.sIn[i];
    w.piece = L.piece[i];
    for (int k = 0; k < 4; ++k) w.acc[k] = L.acc[k][i];
    if constexpr (kIso)
      for (int k = 0; k < 3; ++k) {
        w.pIn.g[k] = uint32_t(L.pg[k][i]);
        w.pIn.w[k] = L.pw[k][i];
      }
  };
  // The ray of the tile's next pixel into lane i; false when the tile has no more.
  auto finish = [&](int i) {
    const Walk& w = walks(i);
    outs(i).acc = w.acc;
    stats.cellSteps += w.cellSteps;
    stats.behindEyeSteps += w.behindEye;
    stats.ambiguousExits += w.ambiguous;
    storePixel(pixel[i], outs(i));
  };
  // The rays paused at a line test on a surface and a line they go on past (PixelOut::paused),
  // and those whose test is done, to take a lane again before the tile's next pixels do: the
  // thread's, so that their memory stays from tile to tile.
  thread_local std::vector<int> parkedThread, readyThread;  // tile pixels
  thread_local std::vector<PelQuery> parkedQueriesThread;
  thread_local std::vector<PelResult> parkedResultsThread;
  std::vector<int>& parked = parkedThread;
  std::vector<int>& ready = readyThread;
  std::vector<PelQuery>& parkedQueries = parkedQueriesThread;
  std::vector<PelResult>& parkedResults = parkedResultsThread;
  parked.clear();
  ready.clear();
  size_t readyNext = 0;
  // The tests q[0, n), test k on isosurface isoOf(k), in runs of one isosurface, 16 at a
  // time (PelDetector::evaluateAll).
  auto runTests = [&](const PelQuery* q, size_t n, auto isoOf, PelResult* out) {
    for (size_t a = 0, b = 0; a < n; a = b) {
      const int iso = isoOf(a);
      for (b = a + 1; b < n && isoOf(b) == iso;) ++b;
      pel_.evaluateAll(q + a, b - a, view.eye, s.isosurfaces[size_t(iso)].pel, stats.pel, &hint, out + a);
    }
  };
  // The parked rays' tests, in the order they paused; each ray's colour as the test leaves
  // it, and its line layers where the test was its first.
  auto runParked = [&] {
    const size_t n = parked.size();
    parkedQueries.resize(n);
    parkedResults.resize(n);
    for (size_t k = 0; k < n; ++k) parkedQueries[k] = outOf[size_t(parked[k])].pausedQuery;
    runTests(parkedQueries.data(), n, [&](size_t k) { return outOf[size_t(parked[k])].pausedIso; },
             parkedResults.data());
    if (readyNext == ready.size()) {
      ready.clear();
      readyNext = 0;
    }
    for (size_t k = 0; k < n; ++k) {
      PixelOut& out = outOf[size_t(parked[k])];
      const PelResult& r = parkedResults[k];
      if (out.pausedFirst) {
        out.line = r.line;
        if (r.valid) {
          out.lineStrength = r.strength;
          out.lineScaled = r.scaled;
        }
      }
      walkOf[size_t(parked[k])].acc = r.line ? out.pausedWithLine : out.pausedWithout;
      out.paused = false;
      ready.push_back(parked[k]);
    }
    parked.clear();
  };
  // A ray paused in a segment whose next cell the vector step had taken (Walk::tail): the
  // rest of that segment, as walkStep would have integrated it. Returns false where the ray
  // ends (early termination), else true, with outs(i).paused where it pauses again.
  auto resume = [&](int i) {
    Walk& w = walks(i);
    const Segment g{w.tailTet, w.tailT, w.tailS, w.tIn, w.sIn,
                    0.0f, w.tailS, w.tStart, &w.tailPIn, &w.pIn, &w.frame};
    float ta = w.resumeT, sa = w.resumeS;
    int piece = -1;
    const int paused =
        integrateSegment<kVolume, kIso>(s, view, g, w.resumeIso, ta, sa, piece, w.acc, outs(i), stats);
    if (paused >= 0) {
      w.resumeIso = paused;
      w.resumeT = ta;
      w.resumeS = sa;
      return true;
    }
    w.tail = false;
    w.resumeIso = -1;
    if (w.acc.a >= s.earlyTermination) {
      ++stats.earlyTerminated;
      return false;
    }
    w.piece = piece;
    return true;
  };
  // The ray of covered pixel cv begun into w and out (false: it enters nothing, and its pixel
  // is written).
  auto begin = [&](const Covered& cv, Walk& w, PixelOut& out) {
    const int x = x0 + cv.pixel % tileW, y = y0 + cv.pixel / tileW;
    w = Walk{};
    out = PixelOut{};
    out.pelHint = &hint;
    out.pelWait = waitFor;
    out.framePixel = size_t(y) * size_t(frame.width) + size_t(x);
    out.canPause = pooled;
    out.farthestEntry = cv.farthest;
    const Ray& ray = cv.ray;
    const float back = startDistance(ray);
    out.entriesFrom(coverage, x, y);
    const Ray from{ray.origin - back * ray.direction, ray.direction};
    if (beginWalk<kIso>(from, back, entry, out.firstFace, w, stats, &cv.plane))
      return true;
    storePixel(cv.pixel, out);
    return false;
  };
  // The parked tests run once the tile's pixels run out (fill), all at once: with a run
  // every 16 parked, walking and testing took turns, and the lines cost 1.3-1.6x as much.
  auto park = [&](int i) { parked.push_back(pixel[i]); };
  // Set when parked rays' tests ran because lanes ran out of pixels: the lanes that died
  // waiting take the rays back (the loop below).
  bool revive = false;
  auto fill = [&](int i) {
    for (;;) {
      // A ray whose test is done goes on from the surface: the rest of the segment it paused
      // in (resume), or the tet it paused in again (walkStep).
      while (readyNext < ready.size()) {
        pixel[i] = ready[readyNext++];
        const bool goesOn = walks(i).tail ? resume(i)
                                          : walkStep<kVolume, kIso, false, false>(walks(i), s, view, region,
                                                                                  entry, outs(i), stats, nullptr);
        if (goesOn) {
          if (!outs(i).paused) {
            toLane(i);
            return true;
          }
          park(i);
        } else {
          finish(i);
        }
      }
      if (perPixel && next < begunCount) {
        pixel[i] = begun[size_t(next++)];
        toLane(i);
        return true;
      }
      Covered cv;
      while (!perPixel && nextCovered(cv)) {
        pixel[i] = cv.pixel;
        if (begin(cv, walks(i), outs(i))) {
          toLane(i);
          return true;
        }
      }
      // No pixel left: the parked rays' tests now, so that lanes do not wait for them idle.
      if (parked.empty()) return false;
      runParked();
      revive = true;
    }
  };

  // Every ray of the tile begun before the lanes take them: each one's chain of loads and
  // divisions overlaps the next one's, where a lane waited for it alone (docs/performance.md
  // item 56). All covered pixels first, then their rays: 2-3 % faster on the torso than each
  // ray begun as its pixel is found.
  if (perPixel) {
    thread_local std::vector<Covered> coveredThread;
    std::vector<Covered>& covered = coveredThread;
    covered.resize(size_t(count) + 1);  // the last call of nextCovered finds none
    int coveredCount = 0;
    while (nextCovered(covered[size_t(coveredCount)])) ++coveredCount;
    begun.resize(size_t(coveredCount));
    for (int k = 0; k < coveredCount; ++k) {
      const Covered& cv = covered[size_t(k)];
      if (begin(cv, walkOf[size_t(cv.pixel)], outOf[size_t(cv.pixel)]))
        begun[size_t(begunCount++)] = cv.pixel;
    }
  }
  uint32_t live = 0;
  for (int i = 0; i < N; ++i)
    if (fill(i)) live |= 1u << i;

  const int* const cellBase = reinterpret_cast<const int*>(cells_.data());
  const float* const vertBase = reinterpret_cast<const float*>(vertices_.data());
  const int* const maskBase = region ? reinterpret_cast<const int*>(region->exitMasks.data()) : nullptr;
  const vf zero = c(0.0f), one = c(1.0f), et = c(s.earlyTermination);
  const vi maxSteps = ci(s.maxSteps), boundary = ci(int(kBoundary)), bias = ci(int(kBias));
  uint64_t vectorSteps = 0;

  while (live) {
    const vm lv = liveMask(live);
    // The cell's vertex ids and the new vertex v (the one opposite the entry face).
    // Lanes that are not live read record 0 and vertex 0 (their values are not used).
    const vi face = ldi(L.face);
    alignas(64) int32_t off[N];
    const vi tet = blendi(lv, ci(0), ldi(L.tet));
    // The walked part's mask word of each lane's cell (WalkRegion::exitMasks), asked for
    // first: it depends on the cell alone, so its load overlaps the step's work.
    vi maskWord = ci(0);
    if (maskBase) {
      storei(off, isrl<3>(tet));
      maskWord = loadWords(maskBase, off);
    }
    storei(off, isll<3>(tet));  // 8 words each
    vi q[4], nbs[4];
    loadRecords(cellBase, off, q, nbs);
    vi vid = q[0];
    vid = blendi(ieq(face, ci(1)), vid, q[1]);
    vid = blendi(ieq(face, ci(2)), vid, q[2]);
    vid = blendi(ieq(face, ci(3)), vid, q[3]);
    storei(off, isll<2>(blendi(lv, ci(0), vid)));  // 4 floats each
    vf vp[4];
    loadRows(vertBase, off, vp);
    // Projected into each lane's frame: glm::dot(p - o, axis) = (a.x ax.x + a.y ax.y) + a.z ax.z.
    const vf ax = sub(vp[0], ld(L.o[0])), ay = sub(vp[1], ld(L.o[1])), az = sub(vp[2], ld(L.o[2]));
    const vf px = add(add(mul(ax, ld(L.u[0])), mul(ay, ld(L.u[1]))), mul(az, ld(L.u[2])));
    const vf py = add(add(mul(ax, ld(L.v[0])), mul(ay, ld(L.v[1]))), mul(az, ld(L.v[2])));
    const vf pz = add(add(mul(ax, ld(L.d[0])), mul(ay, ld(L.d[1]))), mul(az, ld(L.d[2])));
    const vf ps = vp[3];
    const vi vidBiased = ixor(vid, bias);

    // The edge values d[k] = D(v -> r[k]) and their sides with the tie rule.
    vf rz[3], rs[3], e[3], dk[3];
    vm pos[3];
    vi rid[3];
    for (int k = 0; k < 3; ++k) {
      rz[k] = ld(L.rz[k]);
      rs[k] = ld(L.rs[k]);
      rid[k] = ldi(L.rid[k]);
      e[k] = ld(L.e[k]);
      dk[k] = sub(mul(px, ld(L.ry[k])), mul(py, ld(L.rx[k])));
      const vm vFirst = igt(rid[k], vidBiased);           // v.id < r[k].id, unsigned
      const vm ge = cmp<_CMP_GE_OQ>(dk[k], zero);         // d >= 0
      const vm nle = cmp<_CMP_NLE_UQ>(dk[k], zero);       // !(d <= 0)
      pos[k] = mblend(vFirst, nle, ge);
    }
    // which = 0, 1, 2 (walkStep's cases); none: ambiguous, left to walkStep.
    const vm m0 = landnot(pos[1], pos[0]), m1 = landnot(pos[2], pos[1]), m2 = landnot(pos[0], pos[2]);
    vm ok = land(lv, lor(m0, lor(m1, m2)));
    // x = r[which+1], y = r[which], o = r[which+2].
    auto pickX = [&](const vf* a) { return blend(m1, blend(m0, a[0], a[1]), a[2]); };
    auto pickY = [&](const vf* a) { return blend(m2, blend(m1, a[0], a[1]), a[2]); };
    const vi oid = ixor(blendi(m2, blendi(m0, rid[0], rid[2]), rid[1]), bias);
    const vf dX = pickX(dk), dY = pickY(dk), eY = pickY(e);
    const vf xz = pickX(rz), xs = pickX(rs), yz = pickY(rz), ys = pickY(rs);
    // The exit face: the local index of r[which+2] in the cell, and the neighbour across it.
    vi nb = nbs[3], exitFace = ci(3);
    for (int k = 2; k >= 0; --k) {
      const vm at = ieq(q[k], oid);
      nb = blendi(at, nb, nbs[k]);
      exitFace = blendi(at, exitFace, ci(k));
    }
    // leave: the lanes that leave the mesh or the walked part here. The vector step integrates
    // their segment too (with the boundary's depth, as walkStep takes it); where the ray
    // enters again is leaveWalk's, below.
    const vm atBoundary = land(ok, ieq(nb, boundary));
    vm leave = atBoundary;
    ok = landnot(ok, atBoundary);
    const vi nbTet = isrl<2>(nb);
    if (maskBase) {
      // The neighbour across the exit face is walked: bit 4 (tet mod 8) + exit face.
      const vi bit = iand(isrlv(maskWord, iadd(isll<2>(iand(tet, ci(7))), exitFace)), ci(1));
      const vm walked = ieq(bit, ci(1));
      leave = lor(leave, landnot(ok, walked));
      ok = land(ok, walked);
    }
    // crossing(v, x, y, d[ix], -e[iy], -d[iy]).
    vf w0 = smax(neg(eY), zero), w1 = smax(neg(dY), zero), w2 = smax(dX, zero);
    const vf sum = add(add(w0, w1), w2);
    const vm flat = cmp<_CMP_NGT_UQ>(sum, zero);  // !(sum > 0)
    const vf inv = div(one, sum);
    const vf third = c(1.0f / 3.0f);
    w0 = blend(flat, mul(w0, inv), third);
    w1 = blend(flat, mul(w1, inv), third);
    w2 = blend(flat, mul(w2, inv), third);
    const vf tIn = ld(L.tIn), sIn = ld(L.sIn), tStart = ld(L.tStart);
    vf tOut = add(add(mul(w0, pz), mul(w1, xz)), mul(w2, yz));
    const vf sOut = add(add(mul(w0, ps), mul(w1, xs)), mul(w2, ys));
    const unsigned boundaryBits = bits(atBoundary);
    alignas(64) int32_t leaveCode[N];
    if (bits(leave)) {
      storei(leaveCode, iadd(isll<2>(tet), exitFace));
      if (boundaryBits) {
        // The boundary's exit depth from its face's plane, in double (boundaryT).
        alignas(64) float t[N];
        store(t, tOut);
        for (uint32_t m = boundaryBits; m; m &= m - 1) {
          const int i = __builtin_ctz(m);
          const glm::vec3 o(L.o[0][i], L.o[1][i], L.o[2][i]), d(L.d[0][i], L.d[1][i], L.d[2][i]);
          // boundaryT, with the face's plane from the tile's cache.
          const double planeT = exitPlane(uint32_t(leaveCode[i])).t(Ray{o, d});
          if (std::isfinite(planeT)) t[i] = static_cast<float>(planeT);
        }
        tOut = ld(t);
      }
    }
    tOut = smax(tOut, tIn);
    vf acc[4];
    for (int k = 0; k < 4; ++k) acc[k] = ld(L.acc[k]);
    const vi steps = ldi(L.steps);
    ok = lor(ok, leave);
    ok = land(ok, igt(maxSteps, steps));           // ++steps > maxSteps: walkStep
    ok = land(ok, cmp<_CMP_GT_OQ>(tOut, tStart));   // in front of the eye
    ok = land(ok, cmp<_CMP_NLT_UQ>(tIn, tStart));   // not clipped at the eye
    const vm accOk = cmp<_CMP_LT_OQ>(acc[3], et);   // composited at all
    // isoGeo: the lanes whose segment crosses an isovalue. The vector step takes their next
    // cell all the same, and their hits and integral are integrateSegment's below, as walkStep
    // has them (a ray that pauses there for its line test resumes the segment, Walk::tail).
    vm isoGeo = mnone();
    if constexpr (kIso) {
      vm crosses = mnone();
      for (int k = 0; k < isoCount; ++k) {
        const vf value = c(s.isosurfaces[size_t(k)].value);
        crosses = lor(crosses, lxor(cmp<_CMP_GE_OQ>(sIn, value), cmp<_CMP_GE_OQ>(sOut, value)));
      }
      isoGeo = landnot(land(ok, crosses), leave);
      leave = landnot(leave, crosses);  // walkStep's
      ok = landnot(ok, crosses);
    }
    // okGeo: the lanes whose next cell the vector step takes (the walk's tests, not the
    // integral's); ok: those of them whose segment it integrates too. The next cell is
    // stored for all of okGeo, so that the next step's loads need not wait for this step's
    // integral; the few lanes of okGeo but not ok have their segment integrated below as
    // walkStep() integrates it.
    vm okGeo;
    vm done = mnone(), crossing = mnone();  // early termination; into the next TF piece
    vi j = ci(0);                           // that piece
    PieceLanes Q;
    bool anyCrossing = false;
    if constexpr (kVolume) {
      // The segment's integral: PreIntegrator::segment's fast paths, within the lane's piece or
      // across one control point into the next piece; anything else is walkStep's.
      const vf len = sub(tOut, tIn);
      ok = land(ok, cmp<_CMP_GT_OQ>(len, zero));
      isoGeo = land(isoGeo, land(cmp<_CMP_GT_OQ>(len, zero), accOk));
      okGeo = lor(ok, isoGeo);
      ok = land(ok, accOk);
      store(L.segS, sIn);
      store(L.segLen, len);
      const PieceLanes P = PieceLanes::load(L.p);
      const vm inPiece = land(cmp<_CMP_GE_OQ>(sOut, P.f[kLo]), cmp<_CMP_LT_OQ>(sOut, P.f[kHi]));
      vf out[4];
      vm segOk;
      crossing = landnot(ok, inPiece);
      j = ldi(L.piece);
      anyCrossing = bits(crossing) != 0;
      if (!anyCrossing) {
        segOk = land(inPiece, thinSegment(P, sIn, sOut, len, land(ok, inPiece), out));
      } else {
        // Into the next piece up or down: split at the control point, each part by the series.
        // The first part's series with the other lanes' whole segments, in one call.
        const vm up = cmp<_CMP_GE_OQ>(sOut, P.f[kHi]);
        j = iadd(j, blendi(up, ci(-1), ci(1)));
        const vm validJ = land(crossing, landnot(igt(pieceCount, j), igt(ci(0), j)));
        Q = permute ? PieceLanes::permute(pieceRows, j, validJ) : PieceLanes::gather(pieceTable, j, validJ);
        const vm qIn = land(cmp<_CMP_GE_OQ>(sOut, Q.f[kLo]), cmp<_CMP_LT_OQ>(sOut, Q.f[kHi]));
        const vf split = blend(up, P.f[kLo], P.f[kHi]);
        const vf d0 = mul(len, div(sub(split, sIn), sub(sOut, sIn))), d1 = sub(len, d0);
        const vm want = land(validJ, qIn);
        vf back[4];
        const vm frontOk = thinSegment(P, sIn, blend(crossing, sOut, split), blend(crossing, len, d0),
                                       lor(land(ok, inPiece), want), out);
        const vm backOk = thinSegment(Q, split, sOut, d1, want, back);
        const vm crossOk =
            land(land(want, land(frontOk, backOk)), land(cmp<_CMP_GE_OQ>(d0, zero), cmp<_CMP_GE_OQ>(d1, zero)));
        // front + (1 - front.a) back in the crossing lanes
        const vf keepFront = sub(one, out[3]);
        for (int k = 0; k < 4; ++k) out[k] = blend(crossing, out[k], add(out[k], mul(keepFront, back[k])));
        segOk = lor(land(inPiece, frontOk), crossOk);
      }
      ok = land(ok, segOk);
      // composite(acc, C): acc += (1 - acc.a) C.
      const vf keep = sub(one, acc[3]);
      for (int k = 0; k < 4; ++k) acc[k] = blend(ok, acc[k], add(acc[k], mul(keep, out[k])));
      done = land(ok, cmp<_CMP_GE_OQ>(acc[3], et));
    } else {
      ok = land(ok, accOk);
      isoGeo = land(isoGeo, accOk);
      okGeo = lor(ok, isoGeo);
    }
    const vm moved = landnot(ok, done);
    const unsigned geoBits = bits(okGeo), isoBits = bits(isoGeo);
    // The leaving lanes the vector step took: their state is what walkStep leaves before
    // leaveWalk (the next cell's fields are overwritten by the lane's next ray or entry).
    const unsigned leaveBits = bits(land(leave, okGeo));
    if constexpr (kIso) {
      if (isoBits) {
        // What the commit below overwrites and integrateSegment needs: the segment's start.
        store(L.isoT, tIn);
        store(L.isoS, sIn);
        storei(L.isoTet, tet);
        for (int k = 0; k < 3; ++k) {
          storei(L.isoPg[k], ldi(L.pg[k]));
          store(L.isoPw[k], ld(L.pw[k]));
        }
      }
    }

    // Commit what the vector step did: the colour for the lanes ok; the step count, the next
    // cell and the ring for the lanes okGeo (walkStep's ring update, per lane; of those, the
    // lanes that end here are refilled before their state is read again).
    const unsigned okBits = bits(ok), doneBits = bits(done);
    vectorSteps += uint64_t(__builtin_popcount(okBits));
    for (int k = 0; k < 4; ++k) store(L.acc[k], acc[k]);  // changed in lanes ok only
    sti(L.steps, okGeo, iadd(steps, ci(1)));
    sti(L.tet, okGeo, nbTet);
    sti(L.face, okGeo, iand(nb, ci(3)));
    st(L.tIn, okGeo, tOut);
    st(L.sIn, okGeo, sOut);
    if (anyCrossing) {
      const vm into = land(moved, crossing);
      sti(L.piece, into, j);
      for (int k = 0; k < kPieceFields; ++k) st(L.p.f[k], into, Q.f[k]);  // their new piece (into is in validJ)
    }
    // Slot k is r[io] (replaced by v, its edge becomes d[iy]) or r[ix] (its edge becomes -d[ix]).
    const vm isO[3] = {m1, m2, m0}, isX[3] = {m2, m0, m1};
    const vf negDX = neg(dX);
    for (int k = 0; k < 3; ++k) {
      const vm o = land(okGeo, isO[k]);
      st(L.rx[k], o, px);
      st(L.ry[k], o, py);
      st(L.rz[k], o, pz);
      st(L.rs[k], o, ps);
      sti(L.rid[k], o, vidBiased);
      st(L.e[k], land(okGeo, lor(isO[k], isX[k])), blend(isX[k], dY, negDX));
    }
    if constexpr (kIso) {
      // pOut = (v, x, y) with the crossing's weights becomes the next cell's pIn.
      const vi xid = ixor(blendi(m1, blendi(m0, rid[0], rid[1]), rid[2]), bias);
      const vi yid = ixor(blendi(m2, blendi(m1, rid[0], rid[1]), rid[2]), bias);
      sti(L.pg[0], okGeo, vid);
      sti(L.pg[1], okGeo, xid);
      sti(L.pg[2], okGeo, yid);
      st(L.pw[0], okGeo, w0);
      st(L.pw[1], okGeo, w1);
      st(L.pw[2], okGeo, w2);
    }
    for (uint32_t m = doneBits; m; m &= m - 1) {
      const int i = __builtin_ctz(m);
      fromLane(i);
      ++stats.earlyTerminated;
      finish(i);
      if (!fill(i)) live &= ~(1u << i);
    }
    // The other live lanes: this step by walkStep(), or for the lanes okGeo its segment alone
    // (with its isosurface hits for the lanes of isoBits).
    for (uint32_t m = (bits(lv) & ~okBits) | (leaveBits & ~doneBits); m; m &= m - 1) {
      const int i = __builtin_ctz(m);
      if (leaveBits & (1u << i)) {
        // Out of the mesh or the walked part: the segment's integral (the vector step's, or
        // as the geoBits lanes below have it), early termination, then leaveWalk, as walkStep.
        glm::vec4 a(L.acc[0][i], L.acc[1][i], L.acc[2][i], L.acc[3][i]);
        if constexpr (kVolume)
          if (!(okBits & (1u << i))) segmentAlone(i, a);
        // Of the lane's state only these outlast the ray's exit: leaveWalk's entry sets the rest.
        Walk& w = walks(i);
        w.acc = a;
        w.steps = L.steps[i];
        if (a.a >= s.earlyTermination) {
          ++stats.earlyTerminated;
        } else if (leaveWalk<kIso>(w, L.tIn[i], uint32_t(leaveCode[i]), view, entry, outs(i), stats)) {
          toLane(i);
          continue;
        }
        finish(i);
        if (!fill(i)) live &= ~(1u << i);
        continue;
      }
      if constexpr (kIso) {
        if (isoBits & (1u << i)) {
          // The lane holds the next cell already; the segment's hits and integral as walkStep
          // has them.
          ++stats.cellSteps;
          FacePoint pIn, pOut;
          RayFrame frame;
          for (int k = 0; k < 3; ++k) {
            pIn.g[k] = uint32_t(L.isoPg[k][i]);
            pIn.w[k] = L.isoPw[k][i];
            pOut.g[k] = uint32_t(L.pg[k][i]);
            pOut.w[k] = L.pw[k][i];
            frame.o[k] = L.o[k][i];
            frame.u[k] = L.u[k][i];
            frame.v[k] = L.v[k][i];
            frame.d[k] = L.d[k][i];
          }
          const Segment g{uint32_t(L.isoTet[i]), L.isoT[i], L.isoS[i], L.tIn[i], L.sIn[i], 0.0f, L.isoS[i],
                          L.tStart[i], &pIn, &pOut, &frame};
          glm::vec4 a(L.acc[0][i], L.acc[1][i], L.acc[2][i], L.acc[3][i]);
          int piece = L.piece[i];
          float ta = g.tIn, sa = g.sIn;
          const int paused = integrateSegment<kVolume, kIso>(s, view, g, 0, ta, sa, piece, a, outs(i), stats);
          if (paused >= 0) {
            // The rest of the segment once the test is done (resume()).
            fromLane(i);
            Walk& w = walks(i);
            w.tail = true;
            w.tailTet = g.tet;
            w.tailT = g.tIn;
            w.tailS = g.sIn;
            w.tailPIn = pIn;
            w.resumeIso = paused;
            w.resumeT = ta;
            w.resumeS = sa;
            w.acc = a;
            park(i);
            if (!fill(i)) live &= ~(1u << i);
          } else if (a.a >= s.earlyTermination) {
            fromLane(i);
            walks(i).acc = a;
            ++stats.earlyTerminated;
            finish(i);
            if (!fill(i)) live &= ~(1u << i);
          } else {
            for (int k = 0; k < 4; ++k) L.acc[k][i] = a[k];
            if constexpr (kVolume) putPiece(i, piece, L.sIn[i]);
          }
          continue;
        }
      }
      if constexpr (kVolume) {
        if (geoBits & (1u << i)) {
          // walkStep's integral of a segment in front of the eye without isosurface
          // crossings; the lane already holds the next cell.
          glm::vec4 a(L.acc[0][i], L.acc[1][i], L.acc[2][i], L.acc[3][i]);
          int piece = segmentAlone(i, a);
          if (a.a >= s.earlyTermination) {
            fromLane(i);
            walks(i).acc = a;
            ++stats.earlyTerminated;
            finish(i);
            if (!fill(i)) live &= ~(1u << i);
          } else {
            for (int k = 0; k < 4; ++k) L.acc[k][i] = a[k];
            putPiece(i, piece, L.sIn[i]);
          }
          continue;
        }
      }
      fromLane(i);
      if (walkStep<kVolume, kIso, false, false>(walks(i), s, view, region, entry, outs(i), stats, nullptr)) {
        if (!outs(i).paused) {
          toLane(i);
          continue;
        }
        park(i);  // its line test first
      } else {
        finish(i);
      }
      if (!fill(i)) live &= ~(1u << i);
    }
    // Rays whose tests ran when the pixels ran out: back into the lanes that died.
    if (revive) {
      revive = false;
      for (int i = 0; i < N; ++i)
        if (!(live & (1u << i)) && readyNext < ready.size() && fill(i)) live |= 1u << i;
    }
  }
  stats.cellSteps += vectorSteps;
  stats.packetSteps += vectorSteps;
  // The tests that waited, in the order their rays met the surface, and their pixels: the
  // colour with the line where it is one, and the line layers where the test was the ray's
  // first (as writePixel has them). A ray can have several: the first along it with a line is
  // where it would have ended, so they are applied last to first.
  if (!wait.queries.empty()) {
    const size_t n = wait.queries.size();
    wait.results.resize(n);
    if (*std::max_element(wait.order.begin(), wait.order.end()) == 0) {
      runTests(wait.queries.data(), n, [&](size_t k) { return wait.iso[k]; }, wait.results.data());
    } else {
      // The rays' first tests first, then their second ones, ...: each batch of 16 then tests
      // neighbouring hits of one layer, whose stencils the hint (the batch before) shares.
      // In the order the rays met the surface, a ray's second hit follows its first, and the
      // point locations took 1.36x the cells on the torso's translucent surface.
      std::array<uint32_t, 257> start{};
      for (const uint8_t o : wait.order) ++start[size_t(o) + 1];
      for (size_t o = 1; o < start.size(); ++o) start[o] += start[o - 1];
      wait.runs.resize(n);
      for (size_t k = 0; k < n; ++k) wait.runs[start[wait.order[k]]++] = uint32_t(k);
      wait.runQueries.resize(n);
      wait.runResults.resize(n);
      for (size_t k = 0; k < n; ++k) wait.runQueries[k] = wait.queries[wait.runs[k]];
      runTests(wait.runQueries.data(), n, [&](size_t k) { return wait.iso[wait.runs[k]]; },
               wait.runResults.data());
      for (size_t k = 0; k < n; ++k) wait.results[wait.runs[k]] = wait.runResults[k];
    }
    for (size_t k = n; k-- > 0;) {
      const PelResult& r = wait.results[k];
      const size_t i = wait.pixel[k];
      if (r.line) frame.color[i] = overBackground(wait.withLine[k], bg);
      if (wait.first[k] && !frame.lineMask.empty()) {
        frame.lineMask[i] = r.line ? 1 : 0;
        if (r.valid) {
          frame.lineStrength[i] = r.strength;
          frame.lineScaled[i] = r.scaled;
        }
      }
    }
  }
}
