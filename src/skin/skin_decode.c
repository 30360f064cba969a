/* The forearm skin's decoder: module sums, the pressure moment about the grasp's centre, its angle and strength. */
#include "dacpaint/skin.h"

#include "dacpaint/assert.h"
#include "skin_modules.h"

/*
 * The decoder's tables (docs/skin.md, "The decoder's arithmetic"), each read by a chord between two neighbours:
 * 128 segments over [1, 2) for 1/d and over [0, 1] for atan r and sqrt(1 + r^2); the last entries are one segment
 * past the end, for an argument a rounding puts at the end or just beyond. Every entry rounded to nearest.
 */
#define DP_SKIN_SEG_BITS 7 /* 2^7 segments */

/* clang-format off */
/* round(2^31 / (1 + i / 128)), i = 0..128: 2^62 / d for d = 2^31 + i 2^24. */
static const uint32_t recip_tab[129] = {
    2147483648u, 2130836488u, 2114445438u, 2098304633u, 2082408386u, 2066751180u, 2051327664u, 2036132644u,
    2021161080u, 2006408080u, 1991868891u, 1977538899u, 1963413621u, 1949488702u, 1935759908u, 1922223125u,
    1908874354u, 1895709703u, 1882725390u, 1869917734u, 1857283155u, 1844818167u, 1832519380u, 1820383490u,
    1808407283u, 1796587627u, 1784921474u, 1773405851u, 1762037865u, 1750814694u, 1739733588u, 1728791868u,
    1717986918u, 1707316192u, 1696777203u, 1686367527u, 1676084798u, 1665926709u, 1655891006u, 1645975491u,
    1636178018u, 1626496491u, 1616928864u, 1607473140u, 1598127366u, 1588889636u, 1579758086u, 1570730897u,
    1561806289u, 1552982525u, 1544257904u, 1535630765u, 1527099483u, 1518662469u, 1510318170u, 1502065065u,
    1493901668u, 1485826524u, 1477838209u, 1469935331u, 1462116526u, 1454380460u, 1446725826u, 1439151345u,
    1431655765u, 1424237860u, 1416896428u, 1409630292u, 1402438301u, 1395319325u, 1388272257u, 1381296015u,
    1374389535u, 1367551776u, 1360781718u, 1354078359u, 1347440720u, 1340867839u, 1334358772u, 1327912594u,
    1321528399u, 1315205296u, 1308942414u, 1302738895u, 1296593901u, 1290506605u, 1284476201u, 1278501893u,
    1272582903u, 1266718465u, 1260907830u, 1255150260u, 1249445032u, 1243791434u, 1238188770u, 1232636354u,
    1227133513u, 1221679586u, 1216273925u, 1210915890u, 1205604855u, 1200340205u, 1195121335u, 1189947649u,
    1184818564u, 1179733506u, 1174691910u, 1169693221u, 1164736894u, 1159822392u, 1154949189u, 1150116765u,
    1145324612u, 1140572228u, 1135859120u, 1131184802u, 1126548799u, 1121950641u, 1117389866u, 1112866020u,
    1108378657u, 1103927337u, 1099511628u, 1095131103u, 1090785345u, 1086473940u, 1082196484u, 1077952576u,
    1073741824u,
};

/* i = 0..129, r = i / 128: atan r in turns x 2^32 (round(atan(r) / 2 pi x 2^32)) and sqrt(1 + r^2) in Q30. */
static const uint32_t atan_mag_tab[130][2] = {
    {0u, 1073741824u}, {5340245u, 1073774592u}, {10679838u, 1073872888u}, {16018129u, 1074036696u},
    {21354465u, 1074265984u}, {26688200u, 1074560712u}, {32018685u, 1074920825u}, {37345276u, 1075346257u},
    {42667331u, 1075836932u}, {47984212u, 1076392760u}, {53295284u, 1077013639u}, {58599915u, 1077699458u},
    {63897482u, 1078450093u}, {69187361u, 1079265409u}, {74468939u, 1080145258u}, {79741605u, 1081089484u},
    {85004756u, 1082097918u}, {90257796u, 1083170380u}, {95500135u, 1084306681u}, {100731191u, 1085506620u},
    {105950391u, 1086769986u}, {111157167u, 1088096559u}, {116350962u, 1089486107u}, {121531227u, 1090938390u},
    {126697423u, 1092453157u}, {131849018u, 1094030150u}, {136985493u, 1095669100u}, {142106335u, 1097369728u},
    {147211045u, 1099131748u}, {152299132u, 1100954867u}, {157370116u, 1102838780u}, {162423527u, 1104783177u},
    {167458907u, 1106787739u}, {172475810u, 1108852139u}, {177473799u, 1110976045u}, {182452450u, 1113159115u},
    {187411349u, 1115401003u}, {192350096u, 1117701353u}, {197268300u, 1120059807u}, {202165583u, 1122475997u},
    {207041579u, 1124949552u}, {211895933u, 1127480095u}, {216728303u, 1130067241u}, {221538359u, 1132710604u},
    {226325781u, 1135409791u}, {231090262u, 1138164404u}, {235831508u, 1140974043u}, {240549235u, 1143838302u},
    {245243172u, 1146756771u}, {249913059u, 1149729037u}, {254558647u, 1152754686u}, {259179700u, 1155833296u},
    {263775993u, 1158964447u}, {268347313u, 1162147713u}, {272893455u, 1165382668u}, {277414230u, 1168668882u},
    {281909457u, 1172005924u}, {286378966u, 1175393362u}, {290822599u, 1178830760u}, {295240206u, 1182317683u},
    {299631651u, 1185853694u}, {303996806u, 1189438356u}, {308335554u, 1193071229u}, {312647786u, 1196751875u},
    {316933406u, 1200479854u}, {321192324u, 1204254728u}, {325424463u, 1208076055u}, {329629752u, 1211943397u},
    {333808132u, 1215856315u}, {337959550u, 1219814369u}, {342083962u, 1223817123u}, {346181336u, 1227864139u},
    {350251643u, 1231954981u}, {354294865u, 1236089213u}, {358310992u, 1240266402u}, {362300021u, 1244486115u},
    {366261957u, 1248747921u}, {370196809u, 1253051391u}, {374104599u, 1257396097u}, {377985350u, 1261781612u},
    {381839095u, 1266207514u}, {385665872u, 1270673379u}, {389465727u, 1275178788u}, {393238710u, 1279723323u},
    {396984877u, 1284306569u}, {400704291u, 1288928113u}, {404397019u, 1293587545u}, {408063135u, 1298284456u},
    {411702716u, 1303018442u}, {415315845u, 1307789099u}, {418902610u, 1312596028u}, {422463104u, 1317438832u},
    {425997422u, 1322317116u}, {429505665u, 1327230490u}, {432987938u, 1332178565u}, {436444350u, 1337160955u},
    {439875013u, 1342177280u}, {443280042u, 1347227159u}, {446659557u, 1352310217u}, {450013680u, 1357426081u},
    {453342536u, 1362574382u}, {456646255u, 1367754753u}, {459924966u, 1372966831u}, {463178803u, 1378210257u},
    {466407904u, 1383484673u}, {469612406u, 1388789728u}, {472792449u, 1394125071u}, {475948178u, 1399490356u},
    {479079736u, 1404885240u}, {482187271u, 1410309382u}, {485270931u, 1415762448u}, {488330866u, 1421244103u},
    {491367227u, 1426754019u}, {494380167u, 1432291869u}, {497369841u, 1437857331u}, {500336404u, 1443450084u},
    {503280012u, 1449069814u}, {506200824u, 1454716207u}, {509098996u, 1460388955u}, {511974689u, 1466087750u},
    {514828063u, 1471812291u}, {517659277u, 1477562279u}, {520468494u, 1483337417u}, {523255875u, 1489137413u},
    {526021581u, 1494961978u}, {528765775u, 1500810825u}, {531488619u, 1506683672u}, {534190278u, 1512580239u},
    {536870912u, 1518500250u}, {539530686u, 1524443432u},
};
/* clang-format on */

dp_status_t dp_skin_config_check(const dp_skin_config_t *cfg)
{
    DP_ASSERT(cfg);
    if (cfg->active_min < 1 || cfg->active_min > 2550 || cfg->us_gain_q30 < 1 || cfg->conf_min_q15 < 0 ||
        cfg->conf_min_q15 > 32767 || cfg->modules_min < 1 || cfg->modules_min > DP_SKIN_N_MODULES)
        return DP_E_RANGE;
    return DP_OK;
}

/*
 * 1 / d for d in [2^31, 2^32): 2^62 / d in (2^30, 2^31], on the chord of recip_tab's segment (bits 30..24 of d)
 * at the 24 bits below, the fraction's product truncated (UMULL's high word). 1/d is convex, so the chord lies
 * above it: the result is 2^62 / d (1 + e) with 0 <= e <= 2^-14 / 4 = 1.53e-5, less 1 LSB of truncation.
 */
static inline uint32_t recip_q62(uint32_t d)
{
    const uint32_t i = (d >> 24) & 127u, f = d << 8;
    const uint32_t r0 = recip_tab[i];
    return r0 - (uint32_t)(((uint64_t)(r0 - recip_tab[i + 1u]) * f) >> 32);
}

void dp_skin_decode(const dp_skin_config_t *cfg, const dp_skin_frame_t *frame, uint32_t forearm_turn,
                    dp_skin_out_t *out)
{
    DP_ASSERT(cfg && frame && out);
    dp_skin_sums_t sums;
    dp_skin_modules(cfg->active_min, frame, &sums);
    const uint32_t n = sums.n, t = sums.t;
    out->n_active = (uint8_t)n;
    if (n == 0) { /* the frames between grasps: return early (2 instructions more on a grasp, about 40 fewer here) */
        out->us_q30 = 0;
        out->dir_turn = 0;
        out->conf_q15 = 0;
        out->confident = 0;
        return;
    }
    const uint64_t us = (uint64_t)t * cfg->us_gain_q30;
    out->us_q30 = (uint32_t)(us >> 30) != 0 ? (int32_t)1 << 30 : (int32_t)us;

    /* The moment about the touched modules' centre, n Σ S v - T Σ v, negated: the push points away from it. Both
       factors of each product are signed 32-bit (n <= 24, T <= 61200): one SMULL and one SMLAL per component.
       |M| < 2^37; above 2^31 (rare: a hard grasp far off the centre) both components are divided by 2^6, truncated
       toward zero (shifts, no division instruction): < 2^-25 of |M|, and then they fit 32 bits. */
    const int32_t ni = (int32_t)n, ti = (int32_t)t;
    int64_t ma = (int64_t)ti * sums.va + (int64_t)-ni * sums.sva;
    int64_t ml = (int64_t)ti * sums.vl + (int64_t)-ni * sums.svl;
    unsigned down = 0;
    if (ma != (int32_t)ma || ml != (int32_t)ml) {
        ma /= 64;
        ml /= 64;
        down = 6;
    }
    const uint32_t ma32 = (uint32_t)ma, ml32 = (uint32_t)ml; /* two's complement, |.| <= 2^31 */
    /* What the end needs, taken now so that fewer values stay live: the half turn of a < 0 with the forearm's
       angle, the sign of atan's term ((+, +) ang, (+, -) -ang, (-, +) 1/2 - ang, (-, -) 1/2 + ang), the
       denominator's reciprocal, the confidence's comparisons. */
    const uint32_t turn = forearm_turn + (ma32 & 0x80000000u), neg = 0u - ((ma32 ^ ml32) >> 31);
    const uint32_t d = n * t; /* [1, 2^21) */
    const unsigned k = (unsigned)__builtin_clz(d);
    const uint32_t rd = recip_q62(d << k);
    const int32_t s0 = 25 - (int32_t)down - (int32_t)k;
    const int32_t cmin = cfg->conf_min_q15, nmin = (int32_t)n - (int32_t)cfg->modules_min;
    const uint32_t xa = ma32 >> 31 ? 0u - ma32 : ma32, xl = ml32 >> 31 ? 0u - ml32 : ml32;
    if ((xa | xl) == 0) { /* no moment: no direction */
        out->dir_turn = 0;
        out->conf_q15 = 0;
        out->confident = 0;
        return;
    }
    /* Both magnitudes scaled by 2^z so that the larger has its top bit at 31 (exact); e = 32 - z + down is |M|'s
       larger component's bit length. */
    const unsigned z = (unsigned)__builtin_clz(xa | xl);
    const uint32_t a = xa << z, l = xl << z;
    /* hi >= lo >= 0: the angle in the quadrant, atan(lo / hi), or a quarter turn less it when |l| > |a|. */
    const unsigned swap = l > a;
    const uint32_t hi = swap ? l : a, lo = swap ? a : l;
    /* r = lo / hi in Q30, [0, 2^30 (1 + 1.53e-5)]: lo 2^62 / hi truncated at bit 32. */
    const uint32_t r = (uint32_t)(((uint64_t)lo * recip_q62(hi)) >> 32);
    /* atan r and sqrt(1 + r^2) on the chord of r's segment (bits 30..23: 0..128) at the 23 bits below. */
    const uint32_t i = r >> (30 - DP_SKIN_SEG_BITS), f = r << (2 + DP_SKIN_SEG_BITS);
    const uint32_t *const am = atan_mag_tab[i];
    uint32_t ang = am[0] + (uint32_t)(((uint64_t)(am[2] - am[0]) * f) >> 32);
    const uint32_t mag = am[1] + (uint32_t)(((uint64_t)(am[3] - am[1]) * f) >> 32);
    if (swap)
        ang = 0x40000000u - ang;
    out->dir_turn = turn + ((ang ^ neg) - neg);

    /* conf = |M| / (n T) in Q15 from Q12 vectors: 2^3 |M| / D, D = n T in [1, 2^21) normalised to Dn = D 2^k,
       and |M| = hi 2^(e - 32) sqrt(1 + r^2): p = hi mag 2^-32 (in [2^29, 2^31)), q = p recip(Dn) 2^-32 (in
       [2^27, 2^30)), and conf = q 2^-s, s = 57 - e - k = 25 + z - down - k, truncated, saturated at 32767. s in
       [-12, 45] (e in [1, 38], k in [11, 31]): s <= 12 saturates (q 2^-12 >= 2^15), so s is clamped to [0, 31]
       (USAT #5), which changes no result (q < 2^31: a shift by 31 or more leaves 0). */
    const uint32_t p = (uint32_t)(((uint64_t)hi * mag) >> 32);
    const uint32_t q = (uint32_t)(((uint64_t)p * rd) >> 32);
    int32_t s = s0 + (int32_t)z;
    s = s < 0 ? 0 : s > 31 ? 31 : s;
    int32_t c = (int32_t)(q >> s);
    c = c < 0 ? 0 : c > 32767 ? 32767 : c; /* c >= 0: USAT #15 */
    out->conf_q15 = c;
    /* confident: conf >= conf_min and n >= modules_min, both differences' signs at once (no overflow: conf and
       conf_min in [0, 32767], n and modules_min in [0, 24]) */
    out->confident = (uint8_t)(~(uint32_t)((c - cmin) | nmin) >> 31);
}
