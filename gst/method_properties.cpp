// SPDX-License-Identifier: Apache-2.0
// The element's method-parameter properties: ranges, blurbs and flags from the methods' tables.
#include "method_properties.hpp"

#include <gst/gst.h>

#include <algorithm>
#include <cmath>

#include "irnuc/corrector.hpp"
#include "irnuc/number_text.hpp"

namespace irnuc_gst {
namespace {

// GLib validates a value before the element sees it: one outside the spec's range is clamped
// and refused with a g_warning (the property keeps its old value), and NaN always is
// (param_double_validate reports it changed: NaN != NaN), so a pipeline would run on with a
// value other than the one asked for. These subclasses of GLib's int, int64 and double specs
// keep the range gst-inspect shows but accept every value as given: the element then refuses
// an out-of-range or non-finite one when the stream starts, naming the method and its range.
gboolean accept_as_given(GParamSpec*, GValue*) { return FALSE; }

void as_given_class_init(gpointer klass, gpointer) {
  G_PARAM_SPEC_CLASS(klass)->value_validate = accept_as_given;
}

GType as_given_type(GType parent, const char* name) {
  if (const GType t = g_type_from_name(name)) return t;
  GTypeQuery q;
  g_type_query(parent, &q);
  GTypeInfo info{};
  info.class_size = static_cast<guint16>(q.class_size);
  info.instance_size = static_cast<guint16>(q.instance_size);
  info.class_init = as_given_class_init;
  return g_type_register_static(parent, name, &info, static_cast<GTypeFlags>(0));
}

GParamSpec* as_given_spec(GType parent, const char* type_name, const char* name, const char* blurb,
                          GParamFlags f) {
  return static_cast<GParamSpec*>(
      g_param_spec_internal(as_given_type(parent, type_name), name, name, blurb, f));
}

// The methods that declare a name with the same help, auto rule and range: one part of the
// blurb. Their defaults may still differ (mask: 17 for most, 21 for kalman).
struct Group {
  const irnuc::ParamSpec* spec;
  std::vector<std::string> methods, defaults;
};

std::string default_text(const irnuc::ParamSpec& s) {
  if (!s.default_value) return "auto";
  if (s.kind == irnuc::ParamSpec::Kind::boolean) return *s.default_value != 0 ? "true" : "false";
  return irnuc::format_number(*s.default_value);
}

bool same_facts(const irnuc::ParamSpec& a, const irnuc::ParamSpec& b) {
  return a.help == b.help && a.auto_rule == b.auto_rule && a.min == b.min && a.max == b.max &&
         a.odd == b.odd && a.kind == b.kind;
}

// "kalman, kalman-mr: HELP; valid 1 .. 127, odd; default 17 (kalman 21); -1 = auto: RULE".
std::string group_blurb(const Group& g) {
  const irnuc::ParamSpec& s = *g.spec;
  std::string t;
  for (const auto& m : g.methods) t += (t.empty() ? "" : ", ") + m;
  t += ": " + s.help;
  if (s.kind != irnuc::ParamSpec::Kind::boolean) {
    t += "; valid " + irnuc::format_number(s.min) + " .. " + irnuc::format_number(s.max);
    if (s.odd) t += ", odd";
  }
  const bool differ = std::any_of(g.defaults.begin(), g.defaults.end(),
                                  [&](auto& d) { return d != g.defaults[0]; });
  t += "; default " + g.defaults[0];
  if (differ) {
    std::string others;
    for (std::size_t i = 1; i < g.methods.size(); ++i)
      if (g.defaults[i] != g.defaults[0])
        others += (others.empty() ? "" : ", ") + g.methods[i] + " " + g.defaults[i];
    t += " (" + others + ")";
  }
  if (std::find(g.defaults.begin(), g.defaults.end(), "auto") != g.defaults.end()) {
    t += "; -1 = auto (derived from the data)";
    if (!s.auto_rule.empty()) t += ": " + s.auto_rule;
  }
  return t;
}

}  // namespace

std::vector<ParamProp> install_param_properties(GObjectClass* klass, guint first_id) {
  struct Name {
    ParamProp prop;
    double min = 0, max = 0;
    bool all_shared = true;
    std::vector<Group> groups;
  };
  std::vector<Name> names;
  for (const auto& m : irnuc::methods())
    for (const auto& s : m.params) {
      auto it = std::find_if(names.begin(), names.end(),
                             [&](const Name& n) { return n.prop.name == s.name; });
      if (it == names.end()) {
        Name n;
        n.prop.name = s.name;
        n.prop.kind = s.kind;
        n.prop.default_value = s.default_value.value_or(-1);
        n.min = s.min;
        n.max = s.max;
        names.push_back(std::move(n));
        it = names.end() - 1;
      }
      Name& n = *it;
      n.min = std::min(n.min, s.min);
      n.max = std::max(n.max, s.max);
      n.all_shared = n.all_shared && s.shared;
      n.prop.has_auto = n.prop.has_auto || !s.default_value;
      auto g = std::find_if(n.groups.begin(), n.groups.end(),
                            [&](const Group& x) { return same_facts(*x.spec, s); });
      if (g == n.groups.end()) {
        n.groups.push_back({&s, {}, {}});
        g = n.groups.end() - 1;
      }
      g->methods.push_back(m.name);
      g->defaults.push_back(default_text(s));
    }

  std::vector<ParamProp> out;
  guint id = first_id;
  for (auto& n : names) {
    ParamProp& pp = n.prop;
    pp.live = n.all_shared;
    if (pp.has_auto) n.min = std::min(n.min, -1.0);
    std::string blurb;
    for (const auto& g : n.groups) blurb += (blurb.empty() ? "" : " | ") + group_blurb(g);
    if (pp.live)
      blurb += " (may change while playing: applied from the next frame)";
    else
      blurb += " (read when the stream starts)";
    // A method parameter is read when the stream starts (READY to PAUSED): settable in NULL
    // or READY. A live one is applied from the next frame, so it may also follow a control
    // source (gst_object_sync_values in before_transform).
    int flags = G_PARAM_READWRITE | GST_PARAM_MUTABLE_READY;
    if (pp.live) flags |= GST_PARAM_MUTABLE_PLAYING | GST_PARAM_CONTROLLABLE;
    const auto f = static_cast<GParamFlags>(flags);
    const char* name = pp.name.c_str();
    GParamSpec* ps = nullptr;
    switch (pp.kind) {
      case irnuc::ParamSpec::Kind::boolean:
        ps = g_param_spec_boolean(name, name, blurb.c_str(), pp.default_value != 0, f);
        break;
      case irnuc::ParamSpec::Kind::integer: {
        const double lo = std::ceil(n.min), hi = std::floor(n.max);
        pp.wide = lo < G_MININT || hi > G_MAXINT;
        if (pp.wide) {
          ps = as_given_spec(G_TYPE_PARAM_INT64, "IrnucParamInt64", name, blurb.c_str(), f);
          GParamSpecInt64* q = G_PARAM_SPEC_INT64(ps);
          q->minimum = static_cast<gint64>(lo);
          q->maximum = static_cast<gint64>(hi);
          q->default_value = static_cast<gint64>(pp.default_value);
        } else {
          ps = as_given_spec(G_TYPE_PARAM_INT, "IrnucParamInt", name, blurb.c_str(), f);
          GParamSpecInt* q = G_PARAM_SPEC_INT(ps);
          q->minimum = static_cast<gint>(lo);
          q->maximum = static_cast<gint>(hi);
          q->default_value = static_cast<gint>(pp.default_value);
        }
        break;
      }
      case irnuc::ParamSpec::Kind::real: {
        ps = as_given_spec(G_TYPE_PARAM_DOUBLE, "IrnucParamDouble", name, blurb.c_str(), f);
        GParamSpecDouble* q = G_PARAM_SPEC_DOUBLE(ps);
        q->minimum = n.min;
        q->maximum = n.max;
        q->default_value = pp.default_value;
        break;
      }
    }
    // Without G_PARAM_STATIC_STRINGS GLib copies the strings, which may go.
    g_object_class_install_property(klass, id++, ps);
    out.push_back(pp);
  }
  return out;
}

double param_value(const ParamProp& pp, const GValue* value) {
  switch (pp.kind) {
    case irnuc::ParamSpec::Kind::boolean: return g_value_get_boolean(value) ? 1 : 0;
    case irnuc::ParamSpec::Kind::integer:
      return pp.wide ? static_cast<double>(g_value_get_int64(value)) : g_value_get_int(value);
    case irnuc::ParamSpec::Kind::real: return g_value_get_double(value);
  }
  return 0;
}

void set_param_value(const ParamProp& pp, double v, GValue* value) {
  switch (pp.kind) {
    case irnuc::ParamSpec::Kind::boolean: g_value_set_boolean(value, v != 0); break;
    case irnuc::ParamSpec::Kind::integer:
      if (pp.wide)
        g_value_set_int64(value, static_cast<gint64>(v));
      else
        g_value_set_int(value, static_cast<gint>(v));
      break;
    case irnuc::ParamSpec::Kind::real: g_value_set_double(value, v); break;
  }
}

}  // namespace irnuc_gst
