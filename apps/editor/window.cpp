// The editor's window: GLFW for the window and input, Dear ImGui for the panels, the shared
// renderer for the 3D view. Mouse and keys become commands of the command language.
#include <glad/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cmath>
#include <iostream>

#include "editor.h"
#include "semcage/render_gl/headless.h"
#include "semcage/image/image.h"
#include "semcage/render_gl/session_renderer.h"

namespace semcage::editor {
namespace {

// The window's back buffer as drawn (the model and the panels), rows top to bottom.
Image read_window(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(static_cast<std::size_t>(width) * height * 3);
  std::vector<std::uint8_t> rows(image.rgb.size());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y)  // OpenGL's row 0 is the bottom
    std::copy_n(rows.data() + static_cast<std::size_t>(height - 1 - y) * stride, stride, image.rgb.data() + y * stride);
  return image;
}

// An input level meter: -60 dBFS (silence) to 0 dBFS.
void level_meter(double level_db) {
  const float level = std::clamp(static_cast<float>((level_db + 60.0) / 60.0), 0.f, 1.f);
  char label[32];
  std::snprintf(label, sizeof label, "%.0f dB", level_db);
  ImGui::ProgressBar(level, ImVec2(-1, 0), label);
}

struct Ui {
  std::array<char, 512> command{};
  std::array<char, 512> save_path{};
  std::array<char, 512> open_paths[4]{};
  std::array<char, 512> open_session{};
  bool focus_command = false;
  bool confirm_quit = false;
  bool heat_map = false;
  int current_part = 0;  ///< the part whose own threshold the panel shows
  int heat_point = 0;
  int cage_vertices = 100;  ///< the Cage panel's target
};

void copy(std::array<char, 512>& dst, const std::string& s) { std::snprintf(dst.data(), dst.size(), "%s", s.c_str()); }

void parts_tree(Editor& ed, Ui& ui, int p) {
  EditSession& s = *ed.session();
  const Part& part = s.parts().parts[static_cast<std::size_t>(p)];
  ImGuiTreeNodeFlags flags = ImGuiTreeNodeFlags_OpenOnArrow | ImGuiTreeNodeFlags_DefaultOpen;
  if (part.children.empty()) flags |= ImGuiTreeNodeFlags_Leaf;
  if (s.hover().kind == Hover::Kind::Part && s.hover().index == p) flags |= ImGuiTreeNodeFlags_Selected;
  ImGui::PushID(p);
  const ImVec4 c(part.color[0] / 255.f, part.color[1] / 255.f, part.color[2] / 255.f, 1.f);
  ImGui::ColorButton("##c", c, ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
  ImGui::SameLine();
  const bool open = ImGui::TreeNodeEx("##node", flags, "#%d %s (level %d, %zu points)", p, part.tag.c_str(), part.level,
                                      s.control_points_of(p).size());
  if (ImGui::IsItemClicked() && !ImGui::IsItemToggledOpen()) {
    ed.run("select part #" + std::to_string(p));
    ui.current_part = p;
  }
  if (ImGui::IsItemHovered()) s.set_hover({Hover::Kind::Part, p});
  if (open) {
    for (const int c : part.children) parts_tree(ed, ui, c);
    ImGui::TreePop();
  }
  ImGui::PopID();
}

// Enrolment: the sentence to read, centred at the top and large enough to read from a step back.
void enrolment_window(Editor& ed) {
  const Editor::EnrolmentStatus e = ed.enrolment_status();
  if (!e.active) return;
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  const float width = std::min(720.f, vp->Size.x - 32);
  ImGui::SetNextWindowPos(ImVec2(vp->Pos.x + vp->Size.x * 0.5f, vp->Pos.y + 24), ImGuiCond_Always, ImVec2(0.5f, 0));
  ImGui::SetNextWindowSize(ImVec2(width, 0), ImGuiCond_Always);
  ImGui::Begin("Enrolment", nullptr, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoSavedSettings);
  if (e.estimating) {
    ImGui::TextWrapped("%s", e.message.c_str());
  } else {
    ImGui::Text("Read aloud, where you will work, then pause -- sentence %zu of %zu", std::min(e.read + 1, e.total),
                e.total);
    ImGui::ProgressBar(e.total ? static_cast<float>(e.read) / static_cast<float>(e.total) : 0.f, ImVec2(-1, 4), "");
    ImGui::Spacing();
    ImGui::SetWindowFontScale(1.6f);
    ImGui::TextWrapped("%s", e.prompt.c_str());
    ImGui::SetWindowFontScale(1.f);
    ImGui::Spacing();
    level_meter(e.level_db);
    ImGui::TextColored(e.hearing ? ImVec4(0.35f, 0.9f, 0.47f, 1) : ImVec4(0.5f, 0.5f, 0.5f, 1), "%s",
                       e.hearing ? "hearing you..." : "waiting for the sentence");
    ImGui::TextWrapped("%s", e.message.c_str());
  }
  if (!e.estimating) {  // the estimate takes seconds and cannot be interrupted
    if (ImGui::Button("cancel")) ed.cancel_enrolment();
    ImGui::SameLine();
  }
  ImGui::TextDisabled("the model adapts to your voice and room; commands follow with it");
  ImGui::End();
}

// No model loaded: what went wrong, and the inputs or the session to open.
void open_panel(Editor& ed, Ui& ui) {
  ImGui::TextWrapped("No model loaded.");
  for (const auto& e : ed.load_errors) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", e.c_str());
  const char* labels[] = {"mesh", "cage", "annotations", "weights"};
  for (int k = 0; k < 4; ++k) ImGui::InputText(labels[k], ui.open_paths[k].data(), ui.open_paths[k].size());
  if (ImGui::Button("Load"))
    ed.load({ui.open_paths[0].data(), ui.open_paths[1].data(), ui.open_paths[2].data(), ui.open_paths[3].data()});
  ImGui::Separator();
  ImGui::InputText("session", ui.open_session.data(), ui.open_session.size());
  if (ImGui::Button("Reopen session")) ed.open_session(ui.open_session.data());
  ImGui::TextDisabled("a .semcage file: its inputs, coordinates and history");
}

// View: the level, what is drawn, the heat map, framing.
void view_panel(Editor& ed, Ui& ui, EditSession& s, render::SessionRenderer* renderer) {
  if (!ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) return;
  int level = s.level();
  if (ImGui::SliderInt("level", &level, 0, s.parts().max_level())) ed.run("level " + std::to_string(level));
  bool cage = s.view().cage_visible, points = s.view().control_points_visible;
  if (ImGui::Checkbox("cage", &cage)) ed.run(cage ? "show cage" : "hide cage");
  ImGui::SameLine();
  if (ImGui::Checkbox("control points", &points)) ed.run(points ? "show control points" : "hide control points");
  if (renderer && renderer->has_asset_look()) {
    ImGui::SameLine();
    bool texture = s.view().texture_visible;
    if (ImGui::Checkbox("texture (T)", &texture)) ed.run(texture ? "show texture" : "hide texture");
  }
  float size = static_cast<float>(ed.point_size * 100);
  if (ImGui::SliderFloat("point size (% of diagonal)", &size, 0.2f, 6.f, "%.1f")) ed.point_size = size / 100;
  if (ImGui::Checkbox("weights heat map of point", &ui.heat_map) && renderer)
    renderer->set_heat_map(s, ui.heat_map ? ui.heat_point : -1);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(80);
  if (ImGui::InputInt("##hp", &ui.heat_point)) {
    ui.heat_point = std::clamp(ui.heat_point, 0, static_cast<int>(s.rest_cage().num_vertices()) - 1);
    if (ui.heat_map && renderer) renderer->set_heat_map(s, ui.heat_point);
  }
  if (ui.heat_map) ImGui::TextWrapped("red: positive weight, white: 0, blue: negative (MVC in a concave cage)");
  if (ImGui::Button("Frame all (F)")) ed.camera.frame(s.deformed_vertices());
}

// Parts: the threshold, the hierarchy, the last clicked part's own threshold.
void parts_panel(Editor& ed, Ui& ui, EditSession& s) {
  if (!ImGui::CollapsingHeader("Parts", ImGuiTreeNodeFlags_DefaultOpen)) return;
  float tau = static_cast<float>(s.thresholds().global);
  if (ImGui::SliderFloat("threshold", &tau, 0.f, 1.f, "%.4f")) ed.run("threshold " + std::to_string(tau));
  ImGui::SameLine();
  if (ImGui::SmallButton("auto")) ed.run("threshold auto");
  ImGui::BeginChild("tree", ImVec2(0, 220), true);
  parts_tree(ed, ui, 0);
  ImGui::EndChild();
  // The last clicked part's own threshold (live recolouring as it moves).
  const int p = std::clamp(ui.current_part, 0, static_cast<int>(s.parts().parts.size()) - 1);
  bool own = s.thresholds().per_part[static_cast<std::size_t>(p)].has_value();
  if (ImGui::Checkbox(("own threshold for " + s.parts().parts[static_cast<std::size_t>(p)].tag).c_str(), &own))
    ed.run(own ? "threshold " + std::to_string(s.thresholds().global) + " part #" + std::to_string(p)
               : "threshold auto part #" + std::to_string(p));
  if (own) {
    float part_tau = static_cast<float>(s.thresholds().of(p));
    if (ImGui::SliderFloat("part threshold", &part_tau, 0.f, 1.f, "%.4f"))
      ed.run("threshold " + std::to_string(part_tau) + " part #" + std::to_string(p));
  }
}

// Selection: the selected control points.
void selection_panel(Editor& ed, EditSession& s) {
  if (!ImGui::CollapsingHeader("Selection", ImGuiTreeNodeFlags_DefaultOpen)) return;
  std::string sel;
  for (const int j : s.selection()) sel += std::to_string(j) + " ";
  ImGui::TextWrapped("%zu selected: %s", s.selection().size(), sel.c_str());
  if (ImGui::Button("discard all")) ed.run("discard all");
  ImGui::SameLine();
  if (ImGui::Button("select all")) ed.run("select all");
}

// History: undo, redo, reset, and every step to go back to.
void history_panel(Editor& ed, EditSession& s) {
  if (!ImGui::CollapsingHeader("History", ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (ImGui::Button("undo")) ed.run("undo");
  ImGui::SameLine();
  if (ImGui::Button("redo")) ed.run("redo");
  ImGui::SameLine();
  if (ImGui::Button("reset")) ed.run("reset");
  ImGui::BeginChild("history", ImVec2(0, 120), true);
  for (std::size_t k = 0; k < s.history().size(); ++k) {
    ImGui::PushID(static_cast<int>(k));
    if (ImGui::Selectable(s.history()[k].label.c_str(), k == s.history_position())) s.go_to(k);
    ImGui::PopID();
  }
  ImGui::EndChild();
}

// Hands (a replayed hand stream): play, speed, the gesture recognised.
void hands_panel(Editor& ed) {
  gestures::HandReplay* h = ed.hands();
  if (!h || !ImGui::CollapsingHeader("Hands", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::TextWrapped("%s", h->source().c_str());
  if (ImGui::Button(h->playing ? "pause" : "play")) h->playing = !h->playing;
  ImGui::SameLine();
  if (ImGui::Button("restart")) h->restart();
  ImGui::SameLine();
  ImGui::Checkbox("loop", &h->loop);
  ImGui::SameLine();
  ImGui::Checkbox("gaze hovers", &h->driver().gaze_hover);
  float speed = static_cast<float>(h->speed);
  if (ImGui::SliderFloat("speed", &speed, 0.1f, 4.f, "%.2fx")) h->speed = speed;
  ImGui::ProgressBar(h->duration() > 0 ? static_cast<float>(h->time() / h->duration()) : 1.f, ImVec2(-1, 0));
  ImGui::Text("%.2f / %.2f s", h->time(), h->duration());
  const auto& r = h->driver().recognizer();
  if (r.active())
    ImGui::TextColored(ImVec4(0.35f, 0.9f, 0.47f, 1), "gesture: %s",
                       std::string(gestures::gesture_name(r.active_gesture())).c_str());
  else
    ImGui::TextDisabled("no gesture");
}

// Voice: what the recogniser hears, push-to-talk, the enrolment.
void voice_panel(Editor& ed) {
  if (!ImGui::CollapsingHeader("Voice", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const Editor::EnrolmentStatus e = ed.enrolment_status();
  const Editor::VoiceStatus v = ed.voice_status();
  if (e.active) {
    ImGui::TextWrapped("enrolling: sentence %zu of %zu (voice commands pause meanwhile)", std::min(e.read + 1, e.total),
                       e.total);
    if (!e.estimating && ImGui::Button("cancel enrolment")) ed.cancel_enrolment();
    return;
  }
  if (!v.available) {
    ImGui::TextWrapped("voice %s", v.message.c_str());
  } else {
    ImGui::TextWrapped("%s", v.message.c_str());
    bool ptt = v.push_to_talk;
    if (ImGui::Checkbox("push-to-talk (hold V)", &ptt)) ed.set_push_to_talk_mode(ptt);
    level_meter(v.level_db);
    ImGui::TextColored(v.listening ? ImVec4(0.35f, 0.9f, 0.47f, 1) : ImVec4(0.5f, 0.5f, 0.5f, 1), "%s",
                       v.listening ? "listening..." : "waiting for speech");
    ImGui::TextWrapped("last heard: %s", v.last_phrase.empty() ? "-" : v.last_phrase.c_str());
  }
  const std::string adaptation = ed.voice_adaptation();
  ImGui::TextDisabled("%s", adaptation.empty() ? "not enrolled" : ("enrolled: " + adaptation).c_str());
  if (ImGui::Button(adaptation.empty() ? "enrol my voice" : "enrol again")) ed.start_enrolment();
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip(
        "read 30 sentences (about two minutes) where you will work: the recogniser adapts to your voice and room");
}

// Cage: a new automatic cage of so many vertices.
void cage_panel(Editor& ed, Ui& ui) {
  if (!ImGui::CollapsingHeader("Cage")) return;
  ImGui::InputInt("vertices", &ui.cage_vertices, 10, 100);
  ui.cage_vertices = std::clamp(ui.cage_vertices, 4, 5000);
  if (ImGui::Button("make a new cage")) ed.make_new_cage(ui.cage_vertices);
  ImGui::TextDisabled("wraps the mesh (CGAL) and starts a new session with it");
}

// Save: the mesh, cage, annotations, weights or session to a file.
void save_panel(Editor& ed, Ui& ui) {
  if (!ImGui::CollapsingHeader("Save")) return;
  ImGui::InputText("file", ui.save_path.data(), ui.save_path.size());
  if (ImGui::Button("mesh")) ed.run(std::string("save \"") + ui.save_path.data() + "\"");
  ImGui::SameLine();
  if (ImGui::Button("cage")) ed.run(std::string("save cage \"") + ui.save_path.data() + "\"");
  ImGui::SameLine();
  if (ImGui::Button("annotations")) ed.run(std::string("save annotations \"") + ui.save_path.data() + "\"");
  ImGui::SameLine();
  if (ImGui::Button("weights")) ed.run(std::string("save weights \"") + ui.save_path.data() + "\"");
  if (ImGui::Button("session")) ed.save_session(ui.save_path.data());
  ImGui::TextDisabled("autosave: %s", ed.autosave_path().c_str());
}

// The command line and the log.
void command_window(Editor& ed, Ui& ui) {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->Size.x - 8, vp->Size.y - 8), ImGuiCond_Always, ImVec2(1, 1));
  ImGui::SetNextWindowSize(ImVec2(std::min(640.f, vp->Size.x - 390), 190), ImGuiCond_Always);
  ImGui::Begin("command", nullptr, ImGuiWindowFlags_NoCollapse);
  ImGui::BeginChild("log", ImVec2(0, -ImGui::GetFrameHeightWithSpacing()), false);
  for (const auto& m : ed.log)
    ImGui::TextColored(m.error ? ImVec4(1, 0.45f, 0.45f, 1) : ImVec4(0.85f, 0.85f, 0.85f, 1), "%s", m.text.c_str());
  if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY()) ImGui::SetScrollHereY(1.0f);
  ImGui::EndChild();
  if (ui.focus_command) {
    ImGui::SetKeyboardFocusHere();
    ui.focus_command = false;
  }
  ImGui::SetNextItemWidth(-1);
  if (ImGui::InputText("##cmd", ui.command.data(), ui.command.size(), ImGuiInputTextFlags_EnterReturnsTrue)) {
    if (ui.command[0]) ed.run(ui.command.data());
    ui.command[0] = 0;
    ImGui::SetKeyboardFocusHere(-1);
  }
  ImGui::End();
}

// An autosave of these inputs from a run that did not close: restore it or discard it.
void recover_popup(Editor& ed) {
  if (ed.recovery_available()) ImGui::OpenPopup("Recover");
  if (!ImGui::BeginPopupModal("Recover", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("An autosave of these inputs exists:\n%s", ed.autosave_path().c_str());
  if (ImGui::Button("Restore")) {
    ed.recover();
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Discard")) {
    ed.discard_recovery();
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

// Closing with unsaved edits: save and quit, quit without saving, or stay.
void quit_popup(Editor& ed, Ui& ui) {
  if (ui.confirm_quit) ImGui::OpenPopup("Quit");
  if (!ImGui::BeginPopupModal("Quit", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("There are unsaved edits.");
  if (ImGui::Button("Save and quit")) {
    if (ed.save_output()) {
      ui.confirm_quit = false;
      glfwSetWindowShouldClose(glfwGetCurrentContext(), GLFW_TRUE);
    }
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Quit without saving")) {
    ui.confirm_quit = false;
    ed.close_cleanly();
    glfwSetWindowShouldClose(glfwGetCurrentContext(), GLFW_TRUE);
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) {
    ui.confirm_quit = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void panels(Editor& ed, Ui& ui, render::SessionRenderer* renderer) {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(360, 640), ImGuiCond_FirstUseEver);
  ImGui::Begin("semcage");
  if (!ed.loaded()) {
    open_panel(ed, ui);
    ImGui::End();
    return;
  }
  EditSession& s = *ed.session();
  view_panel(ed, ui, s, renderer);
  parts_panel(ed, ui, s);
  selection_panel(ed, s);
  history_panel(ed, s);
  hands_panel(ed);
  voice_panel(ed);
  cage_panel(ed, ui);
  save_panel(ed, ui);
  ImGui::End();

  command_window(ed, ui);
  recover_popup(ed);
  enrolment_window(ed);
  quit_popup(ed, ui);
}

struct Input {
  Editor* ed;
  Ui* ui;
  bool orbiting = false, panning = false;
  double last_x = 0, last_y = 0;
};

void on_close(GLFWwindow* w);

void on_key(GLFWwindow* w, int key, int, int action, int mods) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (key == GLFW_KEY_V && !ImGui::GetIO().WantCaptureKeyboard && action != GLFW_REPEAT) {
    in->ed->set_push_to_talk(action == GLFW_PRESS);  // push-to-talk: heard while held
    return;
  }
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  if (ImGui::GetIO().WantCaptureKeyboard) return;
  Editor& ed = *in->ed;
  const bool ctrl = mods & GLFW_MOD_CONTROL;
  if (ctrl && key == GLFW_KEY_Z)
    ed.run((mods & GLFW_MOD_SHIFT) ? "redo" : "undo");
  else if (ctrl && key == GLFW_KEY_Y)
    ed.run("redo");
  else if (ctrl && key == GLFW_KEY_S)
    ed.save_output();
  else if (key == GLFW_KEY_S || key == GLFW_KEY_ENTER)
    ed.run("select");
  else if (key == GLFW_KEY_D || key == GLFW_KEY_BACKSPACE)
    ed.run("discard");
  else if (key == GLFW_KEY_A && ed.loaded())
    ed.run(ed.session()->selection().empty() ? "select all" : "discard all");
  else if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9)
    ed.run("level " + std::to_string(key - GLFW_KEY_0));
  else if (key == GLFW_KEY_PAGE_UP)
    ed.run("next level");
  else if (key == GLFW_KEY_PAGE_DOWN)
    ed.run("previous level");
  else if (key == GLFW_KEY_C && ed.loaded())
    ed.run(ed.session()->view().cage_visible ? "hide cage" : "show cage");
  else if (key == GLFW_KEY_P && ed.loaded())
    ed.run(ed.session()->view().control_points_visible ? "hide control points" : "show control points");
  else if (key == GLFW_KEY_T && ed.loaded())
    ed.run(ed.session()->view().texture_visible ? "hide texture" : "show texture");
  else if (key == GLFW_KEY_F && ed.loaded())
    ed.camera.frame(ed.session()->deformed_vertices());
  else if (key == GLFW_KEY_SEMICOLON || key == GLFW_KEY_SLASH || key == GLFW_KEY_TAB)
    in->ui->focus_command = true;
  else if (key == GLFW_KEY_ESCAPE) {
    glfwSetWindowShouldClose(w, GLFW_TRUE);
    on_close(w);  // asks first when there are unsaved edits
  }
}

void on_button(GLFWwindow* w, int button, int action, int mods) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (ImGui::GetIO().WantCaptureMouse && action == GLFW_PRESS) return;
  Editor& ed = *in->ed;
  double x, y;
  glfwGetCursorPos(w, &x, &y);
  int width, height;
  glfwGetWindowSize(w, &width, &height);
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    if (action == GLFW_PRESS) {
      const bool over_selection = ed.loaded() && !ed.session()->selection().empty();
      if (mods & GLFW_MOD_CONTROL) {
        if (over_selection) ed.begin_drag(Editor::DragKind::Rotate, x, y, width, height);
      } else if (over_selection && ed.session()->hover().kind == Hover::Kind::None) {
        ed.begin_drag((mods & GLFW_MOD_SHIFT) ? Editor::DragKind::TranslateDepth : Editor::DragKind::Translate, x, y,
                      width, height);
      } else if (ed.loaded() && ed.session()->hover().kind != Hover::Kind::None) {
        // Click selects (a shortcut for saying "select"); a drag after it moves the selection.
        ed.run("select");
        ed.begin_drag((mods & GLFW_MOD_SHIFT) ? Editor::DragKind::TranslateDepth : Editor::DragKind::Translate, x, y,
                      width, height);
      }
    } else if (action == GLFW_RELEASE) {
      ed.end_drag();
    }
  }
  if (button == GLFW_MOUSE_BUTTON_RIGHT) in->orbiting = action == GLFW_PRESS;
  if (button == GLFW_MOUSE_BUTTON_MIDDLE) in->panning = action == GLFW_PRESS;
  in->last_x = x;
  in->last_y = y;
}

void on_cursor(GLFWwindow* w, double x, double y) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  Editor& ed = *in->ed;
  int width, height;
  glfwGetWindowSize(w, &width, &height);
  const double dx = x - in->last_x, dy = y - in->last_y;
  in->last_x = x;
  in->last_y = y;
  if (ed.dragging())
    ed.update_drag(x, y);
  else if (in->orbiting)
    ed.camera.orbit(-dx * 0.01, dy * 0.01);
  else if (in->panning)
    ed.camera.pan(dx, dy, height);
  else if (!ImGui::GetIO().WantCaptureMouse)
    ed.hover(x, y, width, height);
}

void on_scroll(GLFWwindow* w, double, double dy) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (ImGui::GetIO().WantCaptureMouse) return;
  Editor& ed = *in->ed;
  if (glfwGetKey(w, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS || glfwGetKey(w, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS) {
    // Ctrl+wheel scales: the selection about its centroid, or the whole model.
    const double s = std::pow(1.05, dy);
    const bool sel = ed.loaded() && !ed.session()->selection().empty();
    ed.run("scale " + std::to_string(s) + (sel ? " selection" : ""));
  } else {
    ed.camera.zoom(std::pow(0.9, dy));
  }
}

void on_close(GLFWwindow* w) {
  auto* in = static_cast<Input*>(glfwGetWindowUserPointer(w));
  if (in->ed->unsaved()) {
    glfwSetWindowShouldClose(w, GLFW_FALSE);
    in->ui->confirm_quit = true;
  }
}

// A window with an OpenGL 3.3 core context, current; nullptr (said why) when there is none.
GLFWwindow* open_window(const Options& options) {
  glfwSetErrorCallback([](int code, const char* what) { std::cerr << "GLFW error " << code << ": " << what << "\n"; });
  if (!glfwInit()) {
    std::cerr << "error: cannot open a window (no display?); use --screenshot for headless pictures\n";
    return nullptr;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(options.width, options.height, "semcage", nullptr, nullptr);
  if (!window) {
    std::cerr << "error: glfwCreateWindow failed (OpenGL 3.3 core needed)\n";
    glfwTerminate();
    return nullptr;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);
  if (!gladLoadGL(reinterpret_cast<GLADloadfunc>(glfwGetProcAddress))) {
    std::cerr << "error: cannot load OpenGL functions\n";
    return nullptr;
  }
  return window;
}

// What the command line opens: a session, a mesh with a cage made for it, or the inputs; the
// Open panel's fields filled in; then the level and the script on the model opened.
void open_models(Editor& ed, Ui& ui, const Options& options) {
  copy(ui.save_path, options.output.empty() ? "edited.obj" : options.output);
  const bool generate = !options.paths.mesh.empty() && options.paths.cage.empty() && options.auto_cage > 0;
  bool opened = false;
  if (!options.session.empty()) {
    ed.open_session(options.session, options.paths);
    opened = ed.loaded();  // a session that does not fit leaves its inputs loaded, at rest
  } else if (generate) {
    ed.make_new_cage(options.auto_cage);
    opened = ed.loaded();
  } else if (!options.paths.mesh.empty()) {
    opened = ed.load(options.paths);
  }
  const io::ProjectPaths& shown = ed.project() ? ed.project()->paths : options.paths;
  copy(ui.open_paths[0], shown.mesh);
  copy(ui.open_paths[1], shown.cage);
  copy(ui.open_paths[2], shown.annotations);
  copy(ui.open_paths[3], shown.weights);
  copy(ui.open_session, options.session);
  if (opened) {
    if (options.level) ed.run("level " + std::to_string(*options.level));
    if (!options.script.empty()) ed.run_script(options.script);
  }
}

// Mouse and keys to the editor, then ImGui's backends.
void install_input(GLFWwindow* window, Input& input) {
  glfwSetWindowUserPointer(window, &input);
  // Installed before ImGui's backend, which chains to them after updating its own state.
  glfwSetKeyCallback(window, on_key);
  glfwSetMouseButtonCallback(window, on_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSetWindowCloseCallback(window, on_close);
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
}

// The renderer follows the editor's session: a new one for each model (or cage) loaded.
void follow_session(Editor& ed, Ui& ui, std::unique_ptr<render::SessionRenderer>& renderer,
                    const EditSession*& rendered) {
  if (!ed.loaded() || ed.session() == rendered) return;
  renderer = std::make_unique<render::SessionRenderer>(*ed.session());
  rendered = ed.session();
  if (ed.project())
    if (const auto look = io::asset_look(ed.project()->mesh_source); look && look->has_look())
      renderer->set_asset_look(*look);
  // Another model (or cage): the heat map's point must be one of its control points.
  ui.heat_point = std::clamp(ui.heat_point, 0, static_cast<int>(ed.session()->rest_cage().num_vertices()) - 1);
  if (ui.heat_map) renderer->set_heat_map(*ed.session(), ui.heat_point);
}

// The 3D view into the window's fw x fh framebuffer: the session (multisampled into `msaa` and
// resolved when samples > 0), or the background alone when no model is loaded.
void draw_view(Editor& ed, render::SessionRenderer* renderer, int samples,
               std::unique_ptr<render::OffscreenTarget>& msaa, int fw, int fh) {
  if (renderer && fw > 0 && fh > 0) {
    EditSession& s = *ed.session();
    renderer->sync(s);
    renderer->set_capsules(ed.hands() ? ed.hands()->capsules() : std::vector<view::Capsule>{});
    renderer->options.show_cage = s.view().cage_visible;
    renderer->options.show_control_points = s.view().control_points_visible;
    renderer->options.asset_look = s.view().texture_visible;
    renderer->options.point_radius = static_cast<float>(ed.point_size * bounding_box_diagonal(s.rest_mesh().V));
    // Multisampled into our own target and resolved, or straight into the window.
    if (samples > 0 && (!msaa || msaa->width() != fw || msaa->height() != fh))
      msaa = std::make_unique<render::OffscreenTarget>(fw, fh, samples);
    const render::FrameTarget target = samples > 0 ? msaa->target() : render::FrameTarget{0, 0, 0, fw, fh};
    renderer->draw(target, render::to_float(ed.camera.view()), render::to_float(ed.camera.projection(double(fw) / fh)));
    if (samples > 0) msaa->blit_to(0);
  } else {
    glViewport(0, 0, fw, fh);
    glClearColor(0.15f, 0.16f, 0.18f, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }
}

// --capture: the window as drawn, to a PNG. False (said why) when it could not be written.
bool capture_window(const std::string& path, int fw, int fh) {
  try {
    write_png(path, read_window(fw, fh));
    std::cerr << "wrote " << path << " (" << fw << "x" << fh << ", the window)\n";
    return true;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return false;
  }
}

// The editor in the window: the models opened, hands and voice started, frames until the
// window closes, then what is written at exit. Returns the exit code.
int run_editor(GLFWwindow* window, const Options& options) {
  int rc = 0;
  Editor ed(options);
  Ui ui;
  open_models(ed, ui, options);
  Input input{&ed, &ui};
  install_input(window, input);

  std::unique_ptr<render::SessionRenderer> renderer;
  const EditSession* rendered = nullptr;
  // Multisampling costs llvmpipe more than the rest of the frame (docs/performance.md).
  const int samples = options.msaa >= 0 ? options.msaa : (render::software_renderer() ? 0 : 4);
  std::unique_ptr<render::OffscreenTarget> msaa;
  if (!options.hands.empty()) ed.load_hands(options.hands);  // bound to each model loaded
  if (options.voice || options.push_to_talk || !options.voice_wav.empty()) ed.start_voice();
  if (options.voice_enrol) ed.start_enrolment();
  double last_time = glfwGetTime();
  const double opened_at = last_time;
  while (!glfwWindowShouldClose(window)) {
    glfwPollEvents();
    const double now = glfwGetTime();
    ed.advance_hands(std::min(now - last_time, 0.1));  // a stalled frame does not skip gestures
    ed.poll_voice();
    last_time = now;
    follow_session(ed, ui, renderer, rendered);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    panels(ed, ui, renderer.get());
    ImGui::Render();

    int fw, fh;
    glfwGetFramebufferSize(window, &fw, &fh);
    draw_view(ed, renderer.get(), samples, msaa, fw, fh);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!options.capture.empty() && now - opened_at >= options.capture_after && fw > 0 && fh > 0) {
      if (!capture_window(options.capture, fw, fh)) rc = 1;
      glfwSetWindowShouldClose(window, GLFW_TRUE);
    }
    glfwSwapBuffers(window);
    ed.autosave_if_due();
  }
  if (!ed.unsaved()) ed.close_cleanly();
  if (!ed.write_sound_out()) {
    std::cerr << ed.log.back().text << "\n";
    if (rc == 0) rc = 1;
  }
  renderer.reset();
  msaa.reset();
  return rc;
}

}  // namespace

int run_window(const Options& options) {
  GLFWwindow* window = open_window(options);
  if (!window) return 4;
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini littering the working directory
  ImGui::StyleColorsDark();

  const int rc = run_editor(window, options);
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return rc;
}

}  // namespace semcage::editor
