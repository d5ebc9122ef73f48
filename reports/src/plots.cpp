#include "reports/plots.h"

#include <vtkActor.h>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkNew.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>
#include <vtksys/Base64.h>

#include <cstdlib>

#include "metrics/vtk_adapter.h"

namespace rvbench::reports {

bool can_render() {
  const char* d = std::getenv("DISPLAY");
  return d != nullptr && *d != '\0';
}

namespace {
std::vector<unsigned char> grab(vtkRenderWindow* window) {
  window->Render();
  vtkNew<vtkWindowToImageFilter> w2i;
  w2i->SetInput(window);
  w2i->ReadFrontBufferOff();
  w2i->Update();
  vtkNew<vtkPNGWriter> png;
  png->SetWriteToMemory(1);
  png->SetInputConnection(w2i->GetOutputPort());
  png->Write();
  vtkUnsignedCharArray* data = png->GetResult();
  std::vector<unsigned char> out(static_cast<std::size_t>(data->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < data->GetNumberOfTuples(); ++i)
    out[static_cast<std::size_t>(i)] = data->GetValue(i);
  return out;
}

struct ChartCanvas {
  vtkSmartPointer<vtkContextView> view;
  vtkSmartPointer<vtkChartXY> chart;
};

// One view (one render window, one OpenGL context) serves every chart of
// the process: a software OpenGL (llvmpipe under Xvfb) compiles its shaders
// again for every new context, which took about half of a report's time.
vtkContextView* shared_chart_view() {
  static const vtkSmartPointer<vtkContextView> view = [] {
    auto v = vtkSmartPointer<vtkContextView>::New();
    v->GetRenderWindow()->SetOffScreenRendering(1);
    v->GetRenderer()->SetBackground(1, 1, 1);
    return v;
  }();
  return view;
}

ChartCanvas new_chart(const PlotSpec& spec) {
  ChartCanvas c{shared_chart_view(), vtkSmartPointer<vtkChartXY>::New()};
  c.view->GetScene()->ClearItems();
  c.view->GetRenderWindow()->SetSize(spec.width, spec.height);
  c.view->GetScene()->AddItem(c.chart);
  c.chart->SetTitle(spec.title);
  c.chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(spec.x_label);
  c.chart->GetAxis(vtkAxis::LEFT)->SetTitle(spec.y_label);
  if (!spec.x_categories.empty()) {
    vtkAxis* axis = c.chart->GetAxis(vtkAxis::BOTTOM);
    vtkNew<vtkDoubleArray> positions;
    vtkNew<vtkStringArray> labels;
    for (std::size_t i = 0; i < spec.x_categories.size(); ++i) {
      positions->InsertNextValue(static_cast<double>(i));
      labels->InsertNextValue(spec.x_categories[i]);
    }
    axis->SetCustomTickPositions(positions, labels);
    axis->SetBehavior(vtkAxis::FIXED);
    axis->SetRange(-0.5, static_cast<double>(spec.x_categories.size()) - 0.5);
  }
  return c;
}

const unsigned char kColours[][3] = {{31, 119, 180},  {214, 39, 40}, {44, 160, 44},  {255, 127, 14},
                                     {148, 103, 189}, {140, 86, 75}, {127, 127, 127}};
}  // namespace

std::vector<unsigned char> plot_png(const PlotSpec& spec, const std::vector<Series>& series) {
  if (!can_render()) return {};
  auto [view, chart] = new_chart(spec);
  chart->SetShowLegend(true);
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    if (s.x.empty()) continue;
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x, y;
    x->SetName("x");
    y->SetName(s.name.c_str());
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x->InsertNextValue(s.x[i]);
      y->InsertNextValue(s.y[i]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    tables.push_back(table);
    vtkPlot* plot = chart->AddPlot(s.line ? vtkChart::LINE : vtkChart::POINTS);
    plot->SetInputData(table, 0, 1);
    const auto* c =
        kColours[static_cast<std::size_t>(s.colour >= 0 ? s.colour : static_cast<int>(k)) % 7];
    plot->SetColor(c[0], c[1], c[2], 255);
    plot->SetWidth(s.line ? 2.0f : 1.0f);
    static const int kPatterns[] = {vtkPen::SOLID_LINE, vtkPen::DASH_LINE, vtkPen::DOT_LINE,
                                    vtkPen::DASH_DOT_LINE};
    if (s.line)
      plot->GetPen()->SetLineType(kPatterns[static_cast<std::size_t>(std::max(0, s.pattern)) % 4]);
  }
  return grab(view->GetRenderWindow());
}

std::vector<unsigned char> histogram_png(const PlotSpec& spec, const std::vector<int>& counts,
                                         double lo, double hi) {
  if (!can_render() || counts.empty()) return {};
  auto [view, chart] = new_chart(spec);
  vtkNew<vtkTable> table;
  vtkNew<vtkDoubleArray> x;
  vtkNew<vtkDoubleArray> y;
  x->SetName("bin");
  y->SetName("count");
  const double w = (hi - lo) / static_cast<double>(counts.size());
  for (std::size_t i = 0; i < counts.size(); ++i) {
    x->InsertNextValue(lo + (static_cast<double>(i) + 0.5) * w);
    y->InsertNextValue(counts[i]);
  }
  table->AddColumn(x);
  table->AddColumn(y);
  vtkPlot* bar = chart->AddPlot(vtkChart::BAR);
  bar->SetInputData(table, 0, 1);
  bar->SetColor(31, 119, 180, 255);
  return grab(view->GetRenderWindow());
}

std::vector<unsigned char> render_mesh_png(const TriangleMesh& mesh, const std::string& scalar,
                                           double lo, double hi, const std::string& title) {
  if (!can_render() || mesh.empty()) return {};
  const auto poly = to_vtk_polydata(mesh);
  const auto it = mesh.point_data.find(scalar);
  const bool coloured = it != mesh.point_data.end() && it->second.size() == mesh.vertices.size();
  if (coloured) {
    vtkNew<vtkFloatArray> values;
    values->SetName(scalar.c_str());
    for (double v : it->second) values->InsertNextValue(static_cast<float>(v));
    poly->GetPointData()->SetScalars(values);
  }
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(poly);
  vtkNew<vtkLookupTable> lut;
  lut->SetHueRange(0.667, 0.0);
  lut->SetTableRange(lo, hi);
  lut->Build();
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetSize(1200, 420);
  for (int k = 0; k < 3; ++k) {
    vtkNew<vtkPolyDataMapper> mapper;
    mapper->SetInputConnection(normals->GetOutputPort());
    mapper->SetScalarVisibility(coloured);
    mapper->SetLookupTable(lut);
    mapper->SetScalarRange(lo, hi);
    vtkNew<vtkActor> actor;
    actor->SetMapper(mapper);
    if (!coloured) actor->GetProperty()->SetColor(0.85, 0.45, 0.40);
    vtkNew<vtkRenderer> renderer;
    renderer->SetViewport(k / 3.0, 0, (k + 1) / 3.0, 1);
    renderer->SetBackground(1, 1, 1);
    renderer->AddActor(actor);
    renderer->ResetCamera();
    renderer->GetActiveCamera()->Elevation(-60);
    renderer->GetActiveCamera()->Azimuth(120.0 * k);
    renderer->GetActiveCamera()->OrthogonalizeViewUp();
    renderer->ResetCamera();
    if (k == 0) {
      vtkNew<vtkTextActor> text;
      text->SetInput(title.c_str());
      text->GetTextProperty()->SetColor(0, 0, 0);
      text->GetTextProperty()->SetFontSize(16);
      text->SetPosition(10, 390);
      renderer->AddActor2D(text);
    }
    if (k == 2 && coloured) {
      vtkNew<vtkScalarBarActor> bar;
      bar->SetLookupTable(lut);
      bar->SetTitle((scalar + " ").c_str());
      bar->SetNumberOfLabels(5);
      bar->GetTitleTextProperty()->SetColor(0, 0, 0);
      bar->GetLabelTextProperty()->SetColor(0, 0, 0);
      bar->SetWidth(0.15);
      renderer->AddActor2D(bar);
    }
    window->AddRenderer(renderer);
  }
  return grab(window);
}

std::string base64(const std::vector<unsigned char>& bytes) {
  std::string out(bytes.size() * 4 / 3 + 8, '\0');
  const std::size_t n = vtksysBase64_Encode(bytes.data(), bytes.size(),
                                            reinterpret_cast<unsigned char*>(out.data()), 0);
  out.resize(n);
  return out;
}

}  // namespace rvbench::reports
