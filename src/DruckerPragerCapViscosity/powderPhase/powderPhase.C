/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

\*---------------------------------------------------------------------------*/

#include "powderPhase.H"
#include "checkedRead.H"
#include "dimensionedScalar.H"

// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::powderPhase::powderPhase
(
    const fvMesh& mesh,
    const dictionary& viscosityProperties
)
:
    mesh_(mesh),
    twoPhase_(false),
    phaseName_(viscosityProperties.dictName()),
    phaseRho_(0),
    otherRho_(0),
    alphaName_("none"),
    alphaYield_(0.5),
    rhoAmbient_(0),
    pAmbient_(0)
{
    const dictionary& parent = viscosityProperties.parent();
    if (&parent == &dictionary::null || !parent.found("phases"))
    {
        return;
    }

    // The other phase of the mixture's two (incompressibleTwoPhaseMixture)
    const wordList phases(parent.get<wordList>("phases"));
    if (phases.size() != 2 || !phases.found(phaseName_))
    {
        FatalIOErrorInFunction(parent)
            << "DruckerPragerCap: phases " << phases << " of a mixture: "
            << "expected two, one of them " << phaseName_
            << exit(FatalIOError);
    }
    const word& other = phases[0] == phaseName_ ? phases[1] : phases[0];

    twoPhase_ = true;
    phaseRho_ =
        dimensionedScalar("rho", dimDensity, viscosityProperties).value();
    otherRho_ =
        dimensionedScalar("rho", dimDensity, parent.subDict(other)).value();
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

void Foam::powderPhase::read(const dictionary& d)
{
    using namespace checkedRead;
    alphaName_ = d.getOrDefault<word>
    (
        "alphaName",
        twoPhase_ ? IOobject::groupName("alpha", phaseName_) : word("none")
    );
    alphaYield_ = getCheckedOrDefault
    (
        d,
        "alphaYield",
        0.1,
        within(0, 1 + SMALL),
        ">= 0 and <= 1"
    );
    rhoAmbient_ = getCheckedOrDefault
    (
        d,
        "rhoAmbient",
        otherRho_,
        atLeast(0),
        ">= 0"
    );
    pAmbient_ = getCheckedOrDefault(d, "pAmbient", 0, finite(), "finite");
}


void Foam::powderPhase::effectivePressure
(
    volScalarField& pPa,
    const scalar pMin
) const
{
    if (correctsPressure())
    {
        subtractAmbient(pPa);
    }
    if (twoPhase_)
    {
        pPa = max(pPa, dimensionedScalar("pMin", dimPressure, pMin));
    }
}


const Foam::volScalarField& Foam::powderPhase::gh() const
{
    if (!mesh_.foundObject<volScalarField>("gh"))
    {
        FatalErrorInFunction
            << "DruckerPragerCap: rhoAmbient " << rhoAmbient_
            << " kg/m3 and pAmbient " << pAmbient_
            << " Pa need the field gh (g & C - ghRef, as interFoam registers"
            << " it): expected a solver with gravity and gh"
            << exit(FatalError);
    }
    return mesh_.lookupObject<volScalarField>("gh");
}


const Foam::volScalarField& Foam::powderPhase::alpha() const
{
    if (!mesh_.foundObject<volScalarField>(alphaName_))
    {
        FatalErrorInFunction
            << "DruckerPragerCap: alphaName " << alphaName_
            << ": no such field (expected the powder's volume fraction, or"
            << " none)" << exit(FatalError);
    }
    return mesh_.lookupObject<volScalarField>(alphaName_);
}


void Foam::powderPhase::subtractAmbient(volScalarField& pPa) const
{
    pPa -=
        dimensionedScalar("rhoAmbient", dimDensity, rhoAmbient_)*gh()
      + dimensionedScalar("pAmbient", dimPressure, pAmbient_);
}


Foam::tmp<Foam::volScalarField> Foam::powderPhase::yieldFraction() const
{
    // w = alpha/alpha_Y, clipped to [0, 1]
    return volScalarField::New
    (
        "yieldFraction",
        min
        (
            max(alpha(), dimensionedScalar(dimless, Zero))
           /dimensionedScalar("alphaYield", dimless, alphaYield_),
            dimensionedScalar("one", dimless, 1.0)
        )
    );
}


Foam::tmp<Foam::scalarField> Foam::powderPhase::effectivePressure
(
    const label patchi,
    const scalarField& pPa
) const
{
    if (!correctsPressure())
    {
        return tmp<scalarField>::New(pPa);
    }
    return pPa - (rhoAmbient_*gh().boundaryField()[patchi] + pAmbient_);
}


Foam::tmp<Foam::scalarField> Foam::powderPhase::yieldFraction
(
    const label patchi
) const
{
    const label n = mesh_.boundary()[patchi].size();
    if (!weighted())
    {
        return tmp<scalarField>::New(n, scalar(1));
    }
    const scalarField& alphaW = alpha().boundaryField()[patchi];
    return min(max(alphaW, scalar(0))/alphaYield_, scalar(1));
}


// ************************************************************************* //
