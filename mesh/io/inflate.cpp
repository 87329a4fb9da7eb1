// Canonical-Huffman DEFLATE decoder, written from RFC 1951 (block types 0, 1 and 2).
#include "mesh/io/inflate_detail.h"

#include <cstdint>

namespace hexflow::io {

namespace {

struct Bad {
  const char* why;
};

struct Bits {
  const unsigned char* p;
  std::size_t n, pos = 0;
  std::uint32_t buf = 0;
  int cnt = 0;
  int get(int k) {
    while (cnt < k) {
      if (pos >= n) throw Bad{"compressed data cut short"};
      buf |= static_cast<std::uint32_t>(p[pos++]) << cnt;
      cnt += 8;
    }
    const int v = static_cast<int>(buf & ((1u << k) - 1));
    buf >>= k;
    cnt -= k;
    return v;
  }
};

struct Huffman {
  short count[16];
  short symbol[288];
  void build(const short* lengths, int n) {
    for (short& c : count) c = 0;
    for (int s = 0; s < n; ++s) ++count[lengths[s]];
    count[0] = 0;
    short offs[16];
    offs[1] = 0;
    for (int len = 1; len < 15; ++len) offs[len + 1] = static_cast<short>(offs[len] + count[len]);
    for (int s = 0; s < n; ++s)
      if (lengths[s]) symbol[offs[lengths[s]]++] = static_cast<short>(s);
  }
  int decode(Bits& b) const {
    int code = 0, first = 0, index = 0;
    for (int len = 1; len <= 15; ++len) {
      code |= b.get(1);
      const int c = count[len];
      if (code - c < first) return symbol[index + (code - first)];
      index += c;
      first += c;
      first <<= 1;
      code <<= 1;
    }
    throw Bad{"invalid Huffman code"};
  }
};

const short kLenBase[29] = {3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
const short kLenExtra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
const short kDistBase[30] = {1, 2, 3, 4, 5, 7, 9, 13, 17, 25, 33, 49, 65, 97, 129, 193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
const short kDistExtra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};

void codes(Bits& b, std::string& out, const Huffman& lit, const Huffman& dist) {
  while (true) {
    int sym = lit.decode(b);
    if (sym < 256) {
      out.push_back(static_cast<char>(sym));
    } else if (sym == 256) {
      return;
    } else {
      sym -= 257;
      if (sym >= 29) throw Bad{"invalid length code"};
      const int len = kLenBase[sym] + b.get(kLenExtra[sym]);
      const int ds = dist.decode(b);
      if (ds >= 30) throw Bad{"invalid distance code"};
      const std::size_t d = static_cast<std::size_t>(kDistBase[ds] + b.get(kDistExtra[ds]));
      if (d > out.size()) throw Bad{"distance too far back"};
      const std::size_t from = out.size() - d;
      for (int k = 0; k < len; ++k) out.push_back(out[from + static_cast<std::size_t>(k)]);
    }
  }
}

// The fixed Huffman codes of block type 1 (RFC 1951, 3.2.6).
struct FixedCodes {
  Huffman lit, dist;
};
FixedCodes fixed_codes() {
  FixedCodes f;
  short l[288];
  int s = 0;
  for (; s < 144; ++s) l[s] = 8;
  for (; s < 256; ++s) l[s] = 9;
  for (; s < 280; ++s) l[s] = 7;
  for (; s < 288; ++s) l[s] = 8;
  f.lit.build(l, 288);
  short d[30];
  for (short& x : d) x = 5;
  f.dist.build(d, 30);
  return f;
}

}  // namespace

bool zlib_inflate(const unsigned char* p, std::size_t n, std::string& out, std::string& why) {
  try {
    if (n < 2 || (p[0] & 0x0f) != 8 || ((p[0] << 8) | p[1]) % 31 != 0) throw Bad{"not a zlib stream"};
    if (p[1] & 0x20) throw Bad{"zlib preset dictionary not supported"};
    Bits b{p + 2, n - 2};
    int last = 0;
    do {
      last = b.get(1);
      const int type = b.get(2);
      if (type == 0) {
        b.buf = 0;
        b.cnt = 0;
        if (b.pos + 4 > b.n) throw Bad{"compressed data cut short"};
        const unsigned len = b.p[b.pos] | (b.p[b.pos + 1] << 8);
        const unsigned nlen = b.p[b.pos + 2] | (b.p[b.pos + 3] << 8);
        b.pos += 4;
        if (len != (~nlen & 0xffffu)) throw Bad{"stored block length check failed"};
        if (b.pos + len > b.n) throw Bad{"compressed data cut short"};
        out.append(reinterpret_cast<const char*>(b.p + b.pos), len);
        b.pos += len;
      } else if (type == 1) {
        static const FixedCodes fixed = fixed_codes();
        codes(b, out, fixed.lit, fixed.dist);
      } else if (type == 2) {
        const int nlen = b.get(5) + 257, ndist = b.get(5) + 1, ncode = b.get(4) + 4;
        if (nlen > 286 || ndist > 30) throw Bad{"bad dynamic block counts"};
        static const short order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
        short lengths[320] = {0};
        for (int k = 0; k < ncode; ++k) lengths[order[k]] = static_cast<short>(b.get(3));
        Huffman lencode;
        lencode.build(lengths, 19);
        int idx = 0;
        while (idx < nlen + ndist) {
          int sym = lencode.decode(b);
          if (sym < 16) {
            lengths[idx++] = static_cast<short>(sym);
          } else {
            short val = 0;
            int rep;
            if (sym == 16) {
              if (idx == 0) throw Bad{"repeat with no previous length"};
              val = lengths[idx - 1];
              rep = 3 + b.get(2);
            } else if (sym == 17) {
              rep = 3 + b.get(3);
            } else {
              rep = 11 + b.get(7);
            }
            if (idx + rep > nlen + ndist) throw Bad{"too many code lengths"};
            while (rep--) lengths[idx++] = val;
          }
        }
        if (lengths[256] == 0) throw Bad{"no end-of-block code"};
        Huffman lit, dist;
        lit.build(lengths, nlen);
        dist.build(lengths + nlen, ndist);
        codes(b, out, lit, dist);
      } else {
        throw Bad{"invalid block type"};
      }
    } while (!last);
  } catch (const Bad& e) {
    why = e.why;
    return false;
  }
  return true;
}

}  // namespace hexflow::io
