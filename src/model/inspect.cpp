#include "model/inspect.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace kinefit::internal {
namespace {

std::string name(const mjModel* m, mjtObj type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "(unnamed " + std::to_string(id) + ")";
}

const char* jointType(int type) {
  switch (type) {
    case mjJNT_FREE: return "free";
    case mjJNT_BALL: return "ball";
    case mjJNT_SLIDE: return "slide";
    default: return "hinge";
  }
}

bool hasSite(const mjModel* m, const std::string& site) { return mj_name2id(m, mjOBJ_SITE, site.c_str()) >= 0; }

void describeMapping(std::ostringstream& out, const mjModel* m, const Layout& layout, const LayoutMapping& mapping) {
  out << "  mapping '" << mapping.model << "' (root keypoint " << mapping.root_keypoint << ")\n";
  int missing = 0;
  for (size_t k = 0; k < layout.keypoints.size(); ++k) {
    const std::string& site = mapping.keypoint_site[k];
    out << "    " << k << " " << layout.keypoints[k] << " -> ";
    if (site.empty()) {
      out << "not mapped\n";
    } else if (hasSite(m, site)) {
      out << "site " << site << "\n";
    } else {
      out << "site " << site << "  MISSING in the model\n";
      ++missing;
    }
  }
  for (const auto* group : {&mapping.local_links, &mapping.global_links}) {
    const bool local = group == &mapping.local_links;
    for (const LayoutLink& link : *group) {
      const bool ok = hasSite(m, link.site_from) && hasSite(m, link.site_to);
      if (!ok) ++missing;
      out << "    " << (local ? "local  " : "global ") << layout.keypoints[link.keypoint_from] << " -> "
          << layout.keypoints[link.keypoint_to] << "  (sites " << link.site_from << " -> " << link.site_to
          << ")" << (ok ? "" : "  MISSING site") << "\n";
    }
  }
  out << "    " << (missing == 0 ? "all names resolve" : std::to_string(missing) + " names missing") << "\n";
}

}  // namespace

std::string describeModel(const mjModel* m, const std::string& path, const Layout* layout) {
  std::ostringstream out;
  out << "model " << (m->names ? m->names : "") << " (" << path << ")\n";
  out << "nq " << m->nq << ", nv " << m->nv << ", bodies " << m->nbody - 1 << " (plus world), joints " << m->njnt
      << ", geoms " << m->ngeom << ", sites " << m->nsite << "\n";
  out << "\nbodies (parent):\n";
  for (int b = 1; b < m->nbody; ++b) {
    out << "  " << name(m, mjOBJ_BODY, b) << " (" << name(m, mjOBJ_BODY, m->body_parentid[b]) << ")\n";
  }
  out << "\njoints (type, body, range in degrees):\n";
  char line[256];
  for (int j = 0; j < m->njnt; ++j) {
    const int type = m->jnt_type[j];
    std::snprintf(line, sizeof line, "  %-28s %-5s %-14s", name(m, mjOBJ_JOINT, j).c_str(), jointType(type),
                  name(m, mjOBJ_BODY, m->jnt_bodyid[j]).c_str());
    out << line;
    if (type == mjJNT_HINGE && m->jnt_limited[j]) {
      std::snprintf(line, sizeof line, " [%7.1f, %7.1f]", m->jnt_range[2 * j] * 180 / M_PI,
                    m->jnt_range[2 * j + 1] * 180 / M_PI);
      out << line;
    } else if (type == mjJNT_SLIDE && m->jnt_limited[j]) {
      std::snprintf(line, sizeof line, " [%.3f, %.3f] m", m->jnt_range[2 * j], m->jnt_range[2 * j + 1]);
      out << line;
    } else if (type != mjJNT_FREE) {
      out << " unlimited";
    }
    out << "\n";
  }
  out << "\nsites (body):\n";
  for (int s = 0; s < m->nsite; ++s) {
    out << "  " << name(m, mjOBJ_SITE, s) << " (" << name(m, mjOBJ_BODY, m->site_bodyid[s]) << ")\n";
  }
  if (layout) {
    out << "\nlayout " << layout->name << " (" << layout->path << "), " << layout->keypoints.size() << " keypoints\n";
    const std::string model_name = m->names ? m->names : "";
    bool named = false;
    for (const LayoutMapping& mapping : layout->mappings) {
      if (mapping.model == model_name) {
        describeMapping(out, m, *layout, mapping);
        named = true;
      }
    }
    if (!named) {
      out << "  no mapping is written for model '" << model_name << "'; the mappings it has:\n";
      for (const LayoutMapping& mapping : layout->mappings) describeMapping(out, m, *layout, mapping);
    }
  }
  return out.str();
}

}  // namespace kinefit::internal
